"""tonekit's ground floor: what every layer may import, and which imports nothing of tonekit.

``generators``, ``renderer`` and the library (``tonekit.*``) all build on these modules;
they import only the standard library (no NumPy, no GL), so that importing one costs
nothing and can never make a cycle:

- :mod:`.frozen`: read-only copies of TOML data (:func:`~tonekit.core.frozen.freeze`, `thaw`).
- :mod:`.params`: the one parameter descriptor (:class:`~tonekit.core.params.Param`) and
  its kind vocabulary, its checks, descriptions, JSON form and "did you mean".
"""
