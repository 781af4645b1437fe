# neurofield: the page, the REST/websocket API and the 3-D scene in one container.
#   docker build -t neurofield .
#   docker run --rm -p 8000:8000 -p 8080:8080 -v neurofield-data:/data neurofield
# It binds 0.0.0.0 and serves http://localhost:8000 as it is; under another name or address
# add e.g. -e NEUROFIELD_ALLOWED_HOSTS=robot.lan
#          -e NEUROFIELD_ALLOWED_ORIGINS=http://robot.lan:8000,http://robot.lan:8080
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    NEUROFIELD_DATA_DIR=/data

RUN groupadd --system --gid 10001 neurofield \
    && useradd --system --uid 10001 --gid neurofield --home-dir /app --shell /usr/sbin/nologin neurofield \
    && mkdir -p /app /data \
    && chown 10001:10001 /app /data

WORKDIR /app
COPY --chown=10001:10001 . /app

USER 10001:10001
# Installed exactly like the README's first command (a venv at .venv, editable install), with
# the versions CI tested (pip honours PIP_CONSTRAINT).
ENV PIP_CONSTRAINT=/app/.ci/constraints.txt
RUN python3 -m venv /app/.venv && /app/.venv/bin/pip install -e .
# Compile core's kernels into numba's cache now (core/__pycache__), so a container's start
# loads them instead of compiling (the cache is reused when the host CPU matches the build's).
RUN /app/.venv/bin/python -c "import neurofield.core as nf; nf.warm_up()"

ENV PATH=/app/.venv/bin:$PATH
VOLUME ["/data"]
EXPOSE 8000 8080
HEALTHCHECK --interval=30s --timeout=5s --start-period=30s \
    CMD ["python3", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4)"]
CMD ["neurofield", "serve", "--host", "0.0.0.0", "--port", "8000", "--viser-port", "8080"]
