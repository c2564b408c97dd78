"""``tonekit studio``: a local web app to author a tone texture, see it on a model, check it
and save it as a preset.

The app is an ASGI app (Starlette, run by uvicorn; ``pip install 'tonekit[studio]'``) made by
:func:`tonekit.studio.app.create_app`. It only calls into tonekit: the generator registry, the
presets and their schema, the scene and the renderer, the texture QA and the exporters. Its
parts, one job each:

- :mod:`.errors`: the one error type of the HTTP API (status, message, parameter, value);
- :mod:`.hosts`: the ``Host`` names the app answers (loopback, the bind, ``--allowed-host``);
- :mod:`.workspace`: the folder the app may read and write, and the path rules (403);
- :mod:`.inputs`: request bodies checked and turned into tonekit's own arguments;
- :mod:`.jobs`: the worker threads (one for OpenGL) and latest-wins coalescing;
- :mod:`.textures`: texture previews, downloads and their QA;
- :mod:`.looks`: the Look table as JSON, tonekit's render of a view, and exports;
- :mod:`.presets`: shipped and workspace presets, read and saved;
- :mod:`.routes`: one handler a route of the HTTP API, and the static page (``static/``),
  whose controls are built from the descriptors and rules the API serves;
- :mod:`.app`: the guards (host, origin, body cap), what the routes share, the error answers.

Nothing here imports starlette at package import, so ``tonekit studio`` can say which extra
to install when it is missing.
"""
