"""nginx in front of the e2e server, as docker-compose runs it (deploy/nginx.conf: nginx serves
frames itself after the app's frame-access check), for the browser benchmarks: start-server.sh
runs this with TRACKLABEL_E2E_PROXY=nginx. The configuration is the one the backend's tests
run (tests/servers.py: proxy_command); nginx runs in the foreground until it is stopped.

usage: nginx-proxy.py PORT UPSTREAM_PORT MEDIA_DIR TMP_DIR
"""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

from tests.servers import nginx_binary, proxy_command


def main() -> None:
    port, upstream = int(sys.argv[1]), int(sys.argv[2])
    media, tmp = Path(sys.argv[3]), Path(sys.argv[4])
    nginx = nginx_binary()
    if nginx is None:
        sys.exit("nginx-proxy: nginx is not installed (apt-get install nginx)")
    tmp.mkdir(parents=True, exist_ok=True)
    command = proxy_command(nginx, [upstream], port, media.resolve(), tmp)
    os.execv(nginx, command)


if __name__ == "__main__":
    main()
