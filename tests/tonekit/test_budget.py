"""The memory budget: size parsing, the budget's sources, estimates and the refusal message."""

import pytest
from tonekit.renderer.gpu import render_target_bytes

from tonekit import budget
from tonekit.errors import BudgetError, TonekitError, user_error_types


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("8G", 8 * 2**30),
        ("8g", 8 * 2**30),
        ("512M", 512 * 2**20),
        ("2GiB", 2 * 2**30),
        ("2 GB", 2 * 2**30),
        ("1.5G", 3 * 2**29),
        ("100k", 102400),
        ("1e9", 10**9),
        ("4096", 4096),
        ("1T", 2**40),
        (4096, 4096),
    ],
)
def test_parse_bytes(text, expected):
    assert budget.parse_bytes(text) == expected


@pytest.mark.parametrize(
    "text", ["", "lots", "8X", "-1G", "0", "0.1", "G", "8 G B", "nan", True, 1.5]
)
def test_parse_bytes_refuses_bad_text_naming_the_option(text):
    with pytest.raises(BudgetError, match=r"^--max-memory: expected a size") as info:
        budget.parse_bytes(text)
    assert repr(text) in str(info.value)


def test_budget_error_is_a_user_error():
    assert issubclass(BudgetError, TonekitError)
    assert issubclass(BudgetError, user_error_types())


def test_max_memory_explicit_then_environment_then_default(monkeypatch):
    monkeypatch.delenv(budget.ENV_VAR, raising=False)
    assert budget.max_memory() == budget.DEFAULT_MAX_MEMORY
    monkeypatch.setenv(budget.ENV_VAR, "1G")
    assert budget.max_memory() == 2**30
    assert budget.max_memory("2G") == 2 * 2**30
    monkeypatch.setenv(budget.ENV_VAR, "huge")
    with pytest.raises(BudgetError, match=r"^TONEKIT_MAX_MEMORY: .*'huge'"):
        budget.max_memory()


def test_default_fits_a_24_gb_machine_with_room():
    assert 2 * 2**30 <= budget.DEFAULT_MAX_MEMORY <= 12 * 10**9


def test_noise_with_100000_frames_is_refused():
    need = budget.texture_bytes((128, 256), frames=100000)
    assert need == 100000 * 128 * 256 * 4 * 4
    what = "texture noise " + budget.describe((128, 256), frames=100000)
    with pytest.raises(BudgetError) as info:
        budget.check_memory(need, what=what, limit="8G")
    assert str(info.value) == (
        "texture noise 100000 frames x 128 x 256 x 4 float32 needs 48.8 GiB, over the memory "
        "budget of 8.0 GiB (raise it with --max-memory or TONEKIT_MAX_MEMORY)"
    )


def test_check_memory_uses_the_environment_and_names_the_option(monkeypatch):
    monkeypatch.setenv(budget.ENV_VAR, "1M")
    budget.check_memory(2**20, what="x")  # exactly the budget is allowed
    with pytest.raises(BudgetError, match=r"raise it with --frames-budget or TONEKIT"):
        budget.check_memory(2**20 + 1, what="x", option="--frames-budget")
    with pytest.raises(BudgetError, match=r"\(raise it with TONEKIT_MAX_MEMORY\)$"):
        budget.check_memory(2**20 + 1, what="x", option=None)


def test_8k_texture_estimate():
    # One 8192^2 RGBA float32 texture is 1 GiB: a preset with 1024 such frames is 1 TiB.
    assert budget.texture_bytes((8192, 8192)) == 2**30
    assert budget.texture_bytes((8192, 8192), frames=1024) == 2**40
    budget.check_memory(budget.texture_bytes((8192, 8192)), what="8k", limit="8G")
    with pytest.raises(BudgetError, match="needs 1.0 TiB"):
        budget.check_memory(budget.texture_bytes((8192, 8192), frames=1024), what="8k")


def test_texture_bytes_counts_levels_and_channels():
    assert budget.texture_bytes((4, 8), levels=6, channels=1) == 6 * 4 * 8 * 4


@pytest.mark.parametrize(
    ("shape", "kw"),
    [((0, 4), {}), ((4,), {}), ("44", {}), ((4, 4), {"frames": 0}), ((4, 4), {"levels": -1})],
)
def test_texture_bytes_refuses_bad_shapes(shape, kw):
    with pytest.raises(BudgetError):
        budget.texture_bytes(shape, **kw)


def test_render_bytes_reuses_the_renderer_estimate():
    assert budget.render_bytes((640, 480), samples=4) == render_target_bytes((640, 480), samples=4)
    single = budget.render_bytes((640, 480), samples=1)
    assert single < budget.render_bytes((640, 480), samples=4)
    # An animation keeps every colour frame until it is written.
    assert budget.render_bytes((640, 480), frames=100) > single + 100 * 640 * 480 * 16


def test_render_bytes_of_8192_square_is_over_the_default():
    # The render that allocated 7.7 GB before crashing: the estimate refuses it up front.
    need = budget.render_bytes((8192, 8192))
    assert need > 16 * 2**30
    with pytest.raises(BudgetError, match=r"^render 8192x8192 needs \d+\.\d GiB, over"):
        budget.check_memory(need, what="render 8192x8192", limit=budget.DEFAULT_MAX_MEMORY)


def test_format_bytes():
    assert budget.format_bytes(0) == "0 bytes"
    assert budget.format_bytes(1024) == "1.0 KiB"
    assert budget.format_bytes(int(49.2 * 2**30)) == "49.2 GiB"
