"""``python -m kinematics``: the documented command line (``analyze FILE|--preset ID [--json]
[--tol T]``, ``presets``), whose program is :func:`scenes.cli.main`.

This file is the composition root of the command line and the one module of ``kinematics``
allowed to import ``scenes`` (as ``app.py`` is for the browser app): ``--preset`` and
``presets`` read the app's preset files and build its bodies, which the math package must not
know. It only starts the program; nothing imports it, and the layering test
(``tests/test_layers.py``) leaves it out.
"""

from scenes.cli import main

raise SystemExit(main())
