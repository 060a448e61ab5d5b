"""Where the deployment tests find nginx: ``$K8_NGINX``, else on the PATH, else Debian's.

Order: the environment variable :data:`ENV_VAR` (when set it must be an executable file, it is
never silently passed over), ``nginx`` on the PATH, then Debian's :data:`DEBIAN_NGINX` (package
``nginx``; ``/usr/sbin`` is not on a normal user's PATH). Nothing found is an error that names
the package — the tests fail with it, they never skip. The tests run their own nginx on
loopback (:mod:`tests.proxy`), never the system service.

``python -m tests.nginx`` prints the path found (exit 0) or the error (exit 1); `.ci/run` uses
it to decide whether to install the package. Standard library only (it runs before the
virtual environment exists).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

ENV_VAR = "K8_NGINX"
DEBIAN_NGINX = Path("/usr/sbin/nginx")
INSTALL_HINT = ("install Debian's nginx (`apt-get install -y nginx`, as root; the tests run "
                "their own nginx on loopback, not the system service) or set "
                f"{ENV_VAR}=/path/to/nginx")


class NginxNotFound(RuntimeError):
    """No nginx binary where :func:`find_nginx` looks."""


def find_nginx(env: dict[str, str] | None = None, fallback: Path = DEBIAN_NGINX) -> str:
    """``$K8_NGINX``, else ``nginx`` on the PATH, else Debian's ``/usr/sbin/nginx`` (not on
    a normal user's PATH)."""
    env = dict(os.environ) if env is None else env
    given = env.get(ENV_VAR)
    if given:
        if Path(given).is_file() and os.access(given, os.X_OK):
            return given
        raise NginxNotFound(f"{ENV_VAR}={given} is not an executable file; {INSTALL_HINT}")
    found = shutil.which("nginx", path=env.get("PATH", ""))
    if found:
        return found
    if fallback.is_file() and os.access(fallback, os.X_OK):
        return str(fallback)
    raise NginxNotFound(f"nginx not found (looked at ${ENV_VAR}, the PATH and {fallback}); "
                        f"{INSTALL_HINT}")


def main() -> int:
    try:
        print(find_nginx())
    except NginxNotFound as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
