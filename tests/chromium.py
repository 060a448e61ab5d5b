"""Where the browser tests find chromium: ``$K8_CHROMIUM``, else Debian's, else on the PATH.

Order: the environment variable :data:`ENV_VAR` (a path; when set it must be an executable
file, it is never silently passed over), then Debian's :data:`DEFAULT` (package ``chromium``),
then ``chromium`` and ``chromium-browser`` on the PATH (Ubuntu's ``chromium-browser`` package
puts a snap wrapper there; if that one does not start under playwright, point the variable at a
real binary). Nothing found is an error that names the variable and the package — the tests fail
with it, they never skip.

``python -m tests.chromium`` prints the path found (exit 0) or the error (exit 1); `.ci/run`
uses it to decide whether to install the package.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Callable, Mapping

ENV_VAR = "K8_CHROMIUM"
DEFAULT = "/usr/bin/chromium"
ON_PATH = ("chromium", "chromium-browser")
INSTALL = "apt-get install -y chromium"


class ChromiumNotFound(RuntimeError):
    """No usable chromium: the message says where it looked and what to do."""


def is_executable_file(path: str) -> bool:
    return os.path.isfile(path) and os.access(path, os.X_OK)


def find_chromium(
    environ: Mapping[str, str] | None = None,
    which: Callable[[str], str | None] = shutil.which,
    is_executable: Callable[[str], bool] = is_executable_file,
) -> str:
    """The chromium executable the browser tests launch (see the module's docstring)."""
    environ = os.environ if environ is None else environ
    chosen = environ.get(ENV_VAR, "").strip()
    if chosen:
        if not is_executable(chosen):
            raise ChromiumNotFound(
                f"{ENV_VAR}={chosen} is not an executable file: point {ENV_VAR} at the chromium "
                f"binary, or unset it to use {DEFAULT} (Debian's package chromium)")
        return chosen
    if is_executable(DEFAULT):
        return DEFAULT
    for name in ON_PATH:
        found = which(name)
        if found:
            return found
    raise ChromiumNotFound(
        f"chromium not found ({ENV_VAR} is unset, no {DEFAULT}, no {' or '.join(ON_PATH)} on "
        f"the PATH): install Debian's package chromium (`sudo {INSTALL}`) or set "
        f"{ENV_VAR}=/path/to/chromium")


def main() -> int:
    try:
        print(find_chromium())
    except ChromiumNotFound as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
