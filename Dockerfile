# syntax=docker/dockerfile:1
# rotorlab's dashboard in a container, served by app/server.py (the one way to serve; README.md "Serving").
#   docker build -t rotorlab .
#   docker run -p 5006:5006 -e ROTORLAB_ALLOW_WEBSOCKET_ORIGIN=rotorlab.example.org rotorlab
# ROTORLAB_ALLOW_WEBSOCKET_ORIGIN is the comma-separated list of host[:port] the browser uses to reach the app;
# set it to the public host behind a proxy. The other ROTORLAB_* variables below are the defaults; bad values
# stop the container at start with a message naming the variable. Panel's admin page and REST endpoints stay off.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    ROTORLAB_ADDRESS=0.0.0.0 \
    ROTORLAB_PORT=5006 \
    ROTORLAB_ALLOW_WEBSOCKET_ORIGIN=localhost:5006,127.0.0.1:5006 \
    ROTORLAB_NUM_PROCS=1 \
    ROTORLAB_NUM_THREADS=1 \
    ROTORLAB_SESSION_BUDGET=20 \
    NUMBA_CACHE_DIR=/home/rotorlab/.cache/numba

WORKDIR /srv/rotorlab

# The locked install first (its layer is reused while only the app changes), then a non-root user.
COPY pyproject.toml constraints.txt README.md ./
COPY src ./src
RUN pip install --no-cache-dir -c constraints.txt . \
    && useradd --create-home --uid 10001 rotorlab

COPY app ./app
COPY assets ./assets
USER 10001
# The numba kernels compiled into the image, in a cache the user can write (not next to the installed
# sources): a new container then starts in ~10 s instead of compiling them for ~40 s first.
RUN python -m app.server --compile

EXPOSE 5006
HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
    CMD ["python", "-c", "import os, urllib.request as u; u.urlopen('http://127.0.0.1:%s/liveness' % os.environ['ROTORLAB_PORT'], timeout=4)"]

CMD ["python", "-m", "app.server"]
