#!/usr/bin/env bash
# The floors job, and the wheel's test: the package as scripts/test.sh built it, made a
# manylinux wheel by scripts/build-wheel.sh (auditwheel repair; `auditwheel show` must accept
# it), installed in a fresh venv with the lowest versions pyproject.toml allows
# (scripts/floors.txt), running the smoke subset of tests/python that touches each of them
# (numpy, Gymnasium, pandas, pyarrow, Dask, SALib), on the oldest Python allowed where the
# machine has it. Run after scripts/test.sh, which leaves the build in $UNSTUCK_BUILD_DIR
# (default build-test): without that oldest Python, the wheel is made from that build directory
# with that venv, so nothing is compiled again. Downloads go through pip's
# cache (~/.cache/pip), so a machine that ran it once installs from there. Time-boxed: the
# install and the tests get 10 minutes each at most.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${UNSTUCK_BUILD_DIR:-build-test}"
venv="$build/venv"  # scripts/test.sh's, with the build requirements
floors="$build/floors"
[ -x "$venv/bin/python" ] || { echo "test-floors.sh: run scripts/test.sh first ($venv)" >&2; exit 2; }
# The oldest Python pyproject.toml allows (requires-python), where this machine has it (on PATH
# or in pyenv's versions): the floors run on it, the wheel built for it (one more compile of the
# extension, in $floors/python-oldest). Elsewhere they run on python3, and say so.
oldest=$("$venv/bin/python" -c 'import tomllib, re; print(re.search(r">=\s*([0-9.]+)", tomllib.load(open("pyproject.toml", "rb"))["project"]["requires-python"]).group(1))')
interpreter=""
for candidate in $(command -v "python$oldest" || true) \
  $(ls -d "$HOME"/.pyenv/versions/"$oldest".*/bin/"python$oldest" 2>/dev/null || true); do
  # A pyenv shim is on PATH even where that version is not selected: take one that runs.
  if "$candidate" -c 'import venv' >/dev/null 2>&1; then interpreter="$candidate"; break; fi
done
if [ -n "$interpreter" ]; then
  echo "floors on Python $oldest ($interpreter), the oldest pyproject.toml allows"
  builder="$floors/builder"
  [ -x "$builder/bin/python" ] || "$interpreter" -m venv "$builder"
  mapfile -t build_requires < <("$venv/bin/python" -c \
    'import tomllib; print("\n".join(tomllib.load(open("pyproject.toml", "rb"))["build-system"]["requires"]))')
  # pip >= 23.1 takes -C (config settings); an older Python's venv comes with an older pip.
  "$builder/bin/python" -m pip install -q --disable-pip-version-check "pip>=23.1" \
    "${build_requires[@]}"
  wheel=$(bash scripts/build-wheel.sh "$floors/wheel" "$floors/python-oldest" \
    "$builder/bin/python" | tail -1)
else
  interpreter=python3
  echo "floors on $(python3 --version): no Python $oldest on this machine (the oldest pyproject.toml allows)"
  wheel=$(bash scripts/build-wheel.sh "$floors/wheel" "$build/python" "$venv/bin/python" | tail -1)
fi
case "$wheel" in *manylinux*) ;; *) echo "test-floors.sh: not a manylinux wheel: $wheel" >&2; exit 1 ;; esac
"$interpreter" -m venv --clear "$floors/venv"
start=$SECONDS
timeout 600 "$floors/venv/bin/python" -m pip install -q --disable-pip-version-check \
  -r scripts/floors.txt "$wheel"
"$floors/venv/bin/python" -m pip list --disable-pip-version-check 2>/dev/null |
  grep -iE '^(numpy|gymnasium|pandas|pyarrow|dask|distributed|salib|pytest) ' | tr -s ' ' | paste -sd ';'
echo "floors installed in $((SECONDS - start)) s"
start=$SECONDS
# The smoke subset: the detectors and errors (numpy), the envs and wrappers (Gymnasium), the
# runs' DataFrame and Parquet (pandas, pyarrow), a small grid and a small Sobol' sweep (Dask,
# SALib). The installed wheel is the package imported (the checkout's python/ is not on the path).
UNSTUCK_FLOORS=1 timeout 600 "$floors/venv/bin/python" -m pytest -q -p no:cacheprovider \
  --rootdir=tests/python \
  tests/python/test_detectors.py tests/python/test_errors.py tests/python/test_objects.py \
  tests/python/test_forager_env.py tests/python/test_floors.py \
  "tests/python/test_gym.py::test_wrapped_envs_pass_gymnasiums_env_checker" \
  "tests/python/test_simulation.py::test_runs_keep_every_seed_exactly" \
  "tests/python/test_sweep.py::test_the_python_api_takes_a_dict_and_warns_of_wide_intervals" \
  "tests/python/test_sweep.py::test_sweep_results_keep_every_seed_exactly"
echo "floors tests in $((SECONDS - start)) s"
