"""What every ``tonekit`` sub-command shares: one-line errors, one-line warnings, quiet runs.

- :class:`OneLineCommand` / :class:`OneLineGroup`: every error is one ``Error: ...`` line,
  without click's usage banner, and its exit status follows the rule the README states
  ("Exit status"), decided here and nowhere else:

  - 2, a bad command line: whatever click refuses while it parses (an unknown command or
    option, a missing one, a value its type refuses: malformed, out of range, or an unknown
    name, :mod:`tonekit.cli._names`), and every ``click.UsageError`` a command raises
    (options that do not go together, a value the command's tables refuse);
  - 1, a bad input: a ``click.Path`` the filesystem refuses (a folder where a file goes),
    and the user errors of the libraries (:func:`tonekit.errors.user_error_types`: a missing
    or broken file, a budget exceeded...), and :func:`bad_input`;
  - 130, Ctrl-C (``Error: interrupted``).

  Anything else is a bug and keeps its traceback. An unknown option or sub-command gets
  the closest names (:func:`tonekit.core.params.unknown`, the project's one "did you mean").
- :func:`one_line_warnings`: ``warning: MESSAGE`` on stderr, without Python's
  ``file:line: Category`` prefix and source line.
- :func:`option_errors`: tonekit's libraries name the *parameter* in their errors
  (``path: ...``, ``frames: ...``); a command maps those names to its options
  (``-o/--output``, ``--frames``) so the user reads the flag they typed.
- :data:`QUIET_ENV`: ``tonekit -q`` sets ``TONEKIT_QUIET=1`` for the run, which
  :mod:`tonekit.progress` reads, so every command's bars go quiet (each command's own
  ``-q`` is :data:`tonekit.cli._options.quiet_option`).

Examples
--------
>>> import click
>>> @click.command(cls=OneLineCommand)
... @click.option("--n", type=int)
... def f(n):
...     pass
"""

from __future__ import annotations

import os
import re
import warnings
from collections.abc import Iterator, Mapping
from contextlib import contextmanager

import click
from click.shell_completion import CompletionItem

from tonekit.core.params import unknown
from tonekit.errors import user_error_types

#: Environment variable that silences every progress bar (see :mod:`tonekit.progress`).
QUIET_ENV = "TONEKIT_QUIET"

#: Exit status of a run stopped with Ctrl-C (128 + SIGINT), as shells report it.
EXIT_INTERRUPTED = 130


class UsageLine(click.ClickException):
    """A usage error shown as one line (exit status 2, like click's own usage errors)."""

    exit_code = 2


class Interrupted(click.ClickException):
    """Ctrl-C: one line, exit status 130."""

    exit_code = EXIT_INTERRUPTED

    def __init__(self):
        super().__init__("interrupted")


def bad_input(option: str, value, why: str) -> click.ClickException:
    """What ``option`` names cannot be used (a missing or broken file): exit status 1,
    ``Invalid value for OPTION: 'VALUE': WHY`` (worded like a usage error's line)."""
    return click.ClickException(f"Invalid value for {option}: {value!r}: {why}")


#: A group named without a sub-command (click >= 8.2 raises it to show the help).
_NO_ARGS_IS_HELP = getattr(click.exceptions, "NoArgsIsHelpError", ())


def _option_names(ctx: click.Context | None) -> list[str]:
    command = ctx.command if ctx is not None else None
    if command is None:
        return []
    names = [n for p in command.get_params(ctx) for n in (*p.opts, *p.secondary_opts)]
    return [n for n in names if n.startswith("-")]


def _one_line(exc: click.UsageError) -> click.ClickException:
    """The one line of a usage error, with the exit status of the rule (README, "Exit
    status"): 2 for the command line itself; 1 where click's check was of a file (a
    ``click.Path`` the filesystem refuses: missing, a folder, unreadable). A group named
    without a sub-command shows its help (exit status 2), not as an error line."""
    if isinstance(exc, _NO_ARGS_IS_HELP):
        return exc
    if isinstance(exc, click.BadParameter) and isinstance(
        getattr(exc.param, "type", None), click.Path
    ):
        return click.ClickException(exc.format_message())
    if isinstance(exc, click.NoSuchOption):  # "did you mean" from the one helper
        names = _option_names(exc.ctx)
        return UsageLine(unknown("option", exc.option_name, names, listed=False))
    return UsageLine(exc.format_message())


class _OneLineMixin:
    """Turns usage errors, user errors and Ctrl-C into one line each."""

    def parse_args(self, ctx, args):
        try:
            return super().parse_args(ctx, args)
        except click.UsageError as exc:
            raise _one_line(exc) from None

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except click.UsageError as exc:
            raise _one_line(exc) from None
        except user_error_types() as exc:
            raise click.ClickException(str(exc)) from None
        except KeyboardInterrupt:
            raise Interrupted() from None


class OneLineCommand(_OneLineMixin, click.Command):
    """A command whose errors are one line each (see the module docstring)."""


class OneLineGroup(_OneLineMixin, click.Group):
    """A group whose own errors and its sub-commands' are one line each; an unknown
    sub-command gets the closest names ("did you mean").

    Sub-commands it creates with ``@group.command()`` are :class:`OneLineCommand`,
    and sub-groups made with ``@group.group()`` are :class:`OneLineGroup`.
    """

    command_class = OneLineCommand
    group_class = type  # sub-groups are of the same class as their parent
    #: What the sub-commands are, in an unknown one's message.
    unknown_what = "command"

    def resolve_command(self, ctx, args):
        name = args[0] if args else None
        if (
            name
            and not name.startswith("-")
            and not ctx.resilient_parsing  # shell completion: no errors
            and self.get_command(ctx, name) is None
        ):
            raise click.UsageError(unknown(self.unknown_what, name, self.list_commands(ctx)), ctx)
        return super().resolve_command(ctx, args)

    def command_summary(self, ctx, name: str) -> str | None:
        """The one-line help of sub-command ``name`` where it is known without importing it
        (shell completion shows it)."""
        command = self.commands.get(name)
        return command.get_short_help_str() if command is not None else None

    def shell_complete(self, ctx, incomplete):
        """The sub-commands' names from :meth:`list_commands` (tables: no sub-command is
        imported, so completion stays as fast as ``--help``), then the group's options."""
        names = [n for n in self.list_commands(ctx) if n.startswith(incomplete)]
        items = [CompletionItem(n, help=self.command_summary(ctx, n)) for n in names]
        return items + click.Command.shell_complete(self, ctx, incomplete)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    text = " ".join(str(message).split())  # one line, whatever the warning's text
    click.echo(f"warning: {text}", err=True)


@contextmanager
def one_line_warnings() -> Iterator[None]:
    """Show warnings as ``warning: MESSAGE`` lines on stderr while the block runs."""
    saved = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        yield
    finally:
        warnings.showwarning = saved


@contextmanager
def quiet_env(quiet: bool) -> Iterator[None]:
    """Set ``TONEKIT_QUIET=1`` while the block runs when ``quiet`` (restored afterwards)."""
    if not quiet:
        yield
        return
    saved = os.environ.get(QUIET_ENV)
    os.environ[QUIET_ENV] = "1"
    try:
        yield
    finally:
        if saved is None:
            os.environ.pop(QUIET_ENV, None)
        else:
            os.environ[QUIET_ENV] = saved


@contextmanager
def option_errors(names: Mapping[str, str]) -> Iterator[None]:
    """Re-word a library error that names a parameter so that it names the CLI option.

    ``names`` maps the library's parameter name to the option, e.g.
    ``{"path": "-o/--output", "frames": "--frames"}``: an error
    ``"path: output folder does not exist: 'x'"`` becomes
    ``"-o/--output: output folder does not exist: 'x'"``. Other errors pass unchanged.

    Examples
    --------
    >>> from tonekit.errors import TonekitError
    >>> try:
    ...     with option_errors({"path": "-o/--output"}):
    ...         raise TonekitError("path: output folder does not exist: 'x'")
    ... except click.ClickException as exc:
    ...     print(exc.message)
    -o/--output: output folder does not exist: 'x'
    """
    try:
        yield
    except user_error_types() as exc:
        text = str(exc)
        m = re.match(r"([A-Za-z_][\w.]*)(?=:\s)", text)
        if m and m.group(1) in names:
            raise click.ClickException(names[m.group(1)] + text[m.end() :]) from None
        raise
