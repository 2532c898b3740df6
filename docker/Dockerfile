# DP-HIL bench: one image for both the soft-PLC and the bench; compose starts it twice
# with different commands (`hil-bench plc ...` and `hil-bench suite ...`). One image, because
# the soft-PLC and the bench are the same package at the same version: a bench that grades
# a soft-PLC built from other sources would not test what it says.
#
# Build from the repository's root:  docker build -f docker/Dockerfile -t dp-hil-bench .

FROM python:3.11-slim AS build
WORKDIR /src
COPY pyproject.toml README.md ./
COPY vessel_model vessel_model
COPY plc plc
COPY hil_bench hil_bench
RUN pip wheel --no-cache-dir --wheel-dir /wheels .

FROM python:3.11-slim
# numba writes its compiled kernels here (site-packages is not the bench user's to write)
ENV NUMBA_CACHE_DIR=/tmp/numba-cache \
    PYTHONDONTWRITEBYTECODE=1 \
    PIP_NO_CACHE_DIR=1
COPY --from=build /wheels /wheels
RUN pip install /wheels/*.whl && rm -rf /wheels \
    && useradd --create-home --uid 10001 bench
COPY scenarios /opt/dp-hil-bench/scenarios
USER bench
WORKDIR /home/bench
ENTRYPOINT ["hil-bench"]
CMD ["--help"]
