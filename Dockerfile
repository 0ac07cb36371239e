# syntax=docker/dockerfile:1
# rotorlab's dashboard in a container.
#   docker build -t rotorlab .
#   docker run -p 5006:5006 -e BOKEH_ALLOW_WS_ORIGIN=rotorlab.example.org rotorlab
# BOKEH_ALLOW_WS_ORIGIN is the comma-separated list of host[:port] the browser uses to reach the app (Bokeh's
# --allow-websocket-origin); set it to the public host behind a proxy. Panel's admin page stays off.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    BOKEH_ALLOW_WS_ORIGIN=localhost:5006,127.0.0.1:5006

WORKDIR /srv/rotorlab

# The locked install first (its layer is reused while only the app changes), then a non-root user.
COPY pyproject.toml constraints.txt README.md ./
COPY src ./src
RUN pip install --no-cache-dir -c constraints.txt . \
    && useradd --create-home --uid 10001 rotorlab

COPY app ./app
COPY assets ./assets
USER 10001

EXPOSE 5006
HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
    CMD ["python", "-c", "import urllib.request as u; u.urlopen('http://127.0.0.1:5006/liveness', timeout=4)"]

CMD ["panel", "serve", "app/main.py", "--address", "0.0.0.0", "--port", "5006", "--liveness", "--index", "main", "--num-threads", "4"]
