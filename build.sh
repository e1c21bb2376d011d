#!/usr/bin/env bash
# Set up the project and build the FMUs.  Usage:
#   ./build.sh             set up .venv, build dist/ChaplyginSleigh.fmu (FMI 2.0)
#                          and dist/ChaplyginSleigh-fmi3.fmu (FMI 3.0)
#   ./build.sh reproduce   ... then reproduce the paper's results into results/
#   ./build.sh test        ... then run the whole test suite
#   ./build.sh bench       ... then run the benchmarks
#   ./build.sh wheel       ... then write the wheel (harness + both FMUs) to dist/
#   ./build.sh docs        the documentation site with the API reference from the
#                          docstrings (MkDocs + mkdocstrings, warnings as errors)
#                          into build/site/; installs the docs extra if missing
#   ./build.sh sanitize    build both FMUs with AddressSanitizer and
#                          UndefinedBehaviorSanitizer into build/sanitize/ and
#                          run the test suite against them (extra args: pytest's)
#   ./build.sh valgrind    memcheck C hosts that dlopen the FMI 2.0 and 3.0
#                          binaries (closed loop, FMU state, serialisation, reset)
#                          and the native master over the plant and the controller
#   ./build.sh fuzz [S]    libFuzzer campaigns over FMI 2.0 and over FMI 3.0
#                          call sequences, S seconds each (default 60), and
#                          their coverage per file; installs clang if missing
#   ./build.sh cross       cross-compile win64 (mingw-w64) and aarch64-linux
#                          binaries, run each in a C host under wine /
#                          qemu-user against the linux64 run (to 1e-12) and
#                          pack them into dist/; installs the tools if missing
#   ./build.sh clean       remove build/, dist/ and the package data copied into
#                          harness/data/ (*.fmu, *.so, *.ssp not in git); says what
#                          it removes (keeps .venv and harness/data/regression/)
# Only python3 (3.11+) and a C compiler are assumed; everything else is
# installed into .venv (clang for `fuzz` from Debian's packages).  Re-running
# is idempotent and skips work already done.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

PYTHON=${PYTHON:-python3}
CC=${CC:-cc}
CFLAGS_STRICT=(-std=c99 -O2 -Wall -Wextra -Wpedantic -Werror -fPIC -fvisibility=hidden)
COMMON_SOURCES=(fmu/src/plant/sleigh_model.c fmu/src/plant/sleigh_math.c fmu/src/plant/dopri54.c fmu/src/plant/sleigh_instance.c fmu/src/common/sleigh_host.c fmu/src/plant/sleigh_plant.c)
SOURCES=("${COMMON_SOURCES[@]}" fmu/src/plant/fmi2_glue.c)
SOURCES3=("${COMMON_SOURCES[@]}" fmu/src/plant/fmi3_glue.c)
HEADERS=(fmu/src/plant/sleigh_model.h fmu/src/plant/sleigh_math.h fmu/src/common/sleigh_glibc.h fmu/src/plant/dopri54.h fmu/src/plant/sleigh_variables.h fmu/src/plant/sleigh_instance.h fmu/src/common/sleigh_host.h fmu/src/plant/sleigh_plant.h fmu/src/common/sleigh_forward.h fmu/src/common/sleigh_fmi2_glue.h fmu/src/common/sleigh_fmi3_glue.h fmu/src/plant/sleigh_parameters.h)
FMU=dist/ChaplyginSleigh.fmu
FMU3=dist/ChaplyginSleigh-fmi3.fmu
# The controller FMU (issue 12): its own physics-free core and model, over the plant's generic
# host layer (fmu/src/common/sleigh_host.c) and its own glue.
CTRL_COMMON=(fmu/src/controller/controller_core.c fmu/src/controller/controller_instance.c fmu/src/common/sleigh_host.c)
CTRL_SOURCES=("${CTRL_COMMON[@]}" fmu/src/controller/controller_fmi2.c)
CTRL_HEADERS=(fmu/src/controller/controller_core.h fmu/src/controller/controller_instance.h fmu/src/controller/controller_variables.h fmu/src/controller/controller_parameters.h
              fmu/src/common/sleigh_glibc.h fmu/src/common/sleigh_host.h fmu/src/common/sleigh_forward.h fmu/src/common/sleigh_fmi2_glue.h fmu/src/common/sleigh_fmi3_glue.h)
CTRL_SOURCES3=("${CTRL_COMMON[@]}" fmu/src/controller/controller_fmi3.c)
# The C by role: fmu/src/common (what both FMUs share: host layer, glue headers, glibc shim),
# fmu/src/plant, fmu/src/controller; every folder on the include path (the sources/ of each
# FMU are flat: the same #include lines build there).
FMU_INCLUDES=(-Ifmu/src/common -Ifmu/src/plant -Ifmu/src/controller)
CTRL_FMU=dist/SleighController.fmu
CTRL_FMU3=dist/SleighController-fmi3.fmu
SSP=dist/SleighTurn.ssp
# The native master (issue 13): the closed loop of plant + controller FMUs in C, package data.
MASTER_SOURCE=harness/native/master.c
MASTER_LIB=harness/data/sleigh_master.so
# The shooting kernel (issue 20): the limit cycle's period maps and sampled periods in C, package data.
SHOOTING_SOURCE=harness/native/shooting.c
SHOOTING_LIB=harness/data/sleigh_shooting.so

log() { printf '[build] %s\n' "$*" >&2; }

setup_venv() {
    if [ ! -x .venv/bin/python ]; then
        log "creating .venv"
        "$PYTHON" -m venv .venv
    fi
    # Reinstall only when the project metadata changed.
    if [ ! -f .venv/.installed ] || [ pyproject.toml -nt .venv/.installed ]; then
        log "installing the project and its test dependencies"
        .venv/bin/python -m pip install --quiet --upgrade pip
        .venv/bin/python -m pip install --quiet -e '.[test]'
        touch .venv/.installed
    fi
    # The harness's bytecode, written here because an environment with PYTHONDONTWRITEBYTECODE
    # (this project's CI has it) would compile every module from source in every process:
    # ~0.1 s a `sleigh` command and again in each worker.  Only stale files are rewritten; a
    # stale one is never used (Python checks each source's mtime and size).
    .venv/bin/python -m compileall -q -j 0 harness > /dev/null
}

fmi_headers() {
    .venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))'
}

# compile_sources OUT SOURCE... -- [extra flags...]: a shared library, if out of date.
compile_sources() {
    local out=$1; shift
    local sources=()
    while [ "$1" != "--" ]; do sources+=("$1"); shift; done
    shift
    local newest
    local headers=("${HEADERS[@]}")
    case "$out" in *SleighController*) headers=("${CTRL_HEADERS[@]}") ;; esac
    newest=$(ls -t "${sources[@]}" "${headers[@]}" build.sh | head -n 1)
    if [ -f "$out" ] && [ "$out" -nt "$newest" ]; then return 0; fi
    mkdir -p "$(dirname "$out")"
    log "compiling $out"
    "$CC" "${CFLAGS_STRICT[@]}" "$@" -I"$(fmi_headers)" "${FMU_INCLUDES[@]}" -shared -o "$out" "${sources[@]}" -lm
}

# compile_library SOURCE OUT [extra flags...]: a native library of the harness (SOURCE.c with
# its SOURCE.h) into OUT, if out of date.
compile_library() {
    local source=$1 out=$2; shift 2
    if [ -f "$out" ] && [ "$out" -nt "$source" ] && [ "$out" -nt "${source%.c}.h" ] \
        && [ "$out" -nt build.sh ]; then return 0; fi
    mkdir -p "$(dirname "$out")"
    log "compiling $out"
    "$CC" "${CFLAGS_STRICT[@]}" "$@" -I"$(fmi_headers)" -shared -o "$out" "$source" -lm
}

# compile_master OUT [extra flags...]: the native master's shared library.
compile_master() { local out=$1; shift; compile_library "$MASTER_SOURCE" "$out" "$@"; }

# compile_shooting OUT [extra flags...]: the shooting kernel's shared library (no FMA
# contraction: the same bits as the pure-Python reference loop).
compile_shooting() { local out=$1; shift; compile_library "$SHOOTING_SOURCE" "$out" -ffp-contract=off "$@"; }


# compile OUT [extra flags...]: the FMI 2.0 shared library.
compile() {
    local out=$1; shift
    compile_sources "$out" "${SOURCES[@]}" -- "$@"
}

# pack_fmu2 BINARY OUT / pack_fmu3 BINARY OUT
pack_fmu2() {
    .venv/bin/python -m harness.fmu.packaging \
        --model-description fmu/modelDescription.xml \
        --binary "$1" \
        --documentation fmu/documentation/index.html \
        --sources "${SOURCES[@]}" "${HEADERS[@]}" \
        --out "$2"
}
pack_fmu3() {
    .venv/bin/python -m harness.fmu.packaging \
        --model-description fmu/fmi3/modelDescription.xml \
        --binary "$1" \
        --platform x86_64-linux \
        --documentation fmu/fmi3/documentation/index.html \
        --sources "${SOURCES3[@]}" "${HEADERS[@]}" fmu/fmi3/buildDescription.xml \
        --out "$2"
}

# compile_controller OUT [extra flags...]: the FMI 2.0 controller library.
compile_controller() {
    local out=$1; shift
    compile_sources "$out" "${CTRL_SOURCES[@]}" -- "$@"
}
pack_ctrl2() {
    .venv/bin/python -m harness.fmu.packaging \
        --model-description fmu/controller/fmi2/modelDescription.xml \
        --binary "$1" \
        --documentation fmu/controller/fmi2/documentation/index.html \
        --sources "${CTRL_SOURCES[@]}" "${CTRL_HEADERS[@]}" \
        --out "$2"
}

pack_ctrl3() {
    .venv/bin/python -m harness.fmu.packaging \
        --model-description fmu/controller/fmi3/modelDescription.xml \
        --binary "$1" \
        --platform x86_64-linux \
        --documentation fmu/controller/fmi3/documentation/index.html \
        --sources "${CTRL_SOURCES3[@]}" "${CTRL_HEADERS[@]}" fmu/controller/fmi3/buildDescription.xml \
        --out "$2"
}

build_controller() {
    compile_controller build/ctrl/linux64/SleighController.so
    pack_ctrl2 build/ctrl/linux64/SleighController.so "$CTRL_FMU"
    compile_sources build/ctrl/x86_64-linux/SleighController.so "${CTRL_SOURCES3[@]}" --
    pack_ctrl3 build/ctrl/x86_64-linux/SleighController.so "$CTRL_FMU3"
    pack_controller_cross_binaries
}

# The turn as an SSP system: both FMUs under resources/ (issue 12).
build_ssp() {
    .venv/bin/python -m harness.system.turn --plant "$FMU" --controller "$CTRL_FMU" --out "$SSP"
    # The SSP and the FMI 3.0 controller are package data too (sleigh system outside the tree).
    for file in "$SSP" "$CTRL_FMU3"; do
        if ! cmp -s "$file" "harness/data/$(basename "$file")"; then cp "$file" "harness/data/$(basename "$file")"; fi
    done
}

build_fmu() {
    compile build/linux64/ChaplyginSleigh.so
    pack_fmu2 build/linux64/ChaplyginSleigh.so "$FMU"
    compile_sources build/x86_64-linux/ChaplyginSleigh.so "${SOURCES3[@]}" --
    pack_fmu3 build/x86_64-linux/ChaplyginSleigh.so "$FMU3"
    pack_cross_binaries
    # The harness's default FMUs are package data (harness/data/, shipped in the wheel).
    for fmu in "$FMU" "$FMU3"; do
        if ! cmp -s "$fmu" "harness/data/$(basename "$fmu")"; then
            cp "$fmu" "harness/data/$(basename "$fmu")"
        fi
    done
    build_controller
    # The controller FMU and the native master are package data too (sleigh turn's native path).
    if ! cmp -s "$CTRL_FMU" "harness/data/$(basename "$CTRL_FMU")"; then
        cp "$CTRL_FMU" "harness/data/$(basename "$CTRL_FMU")"
    fi
    compile_master "$MASTER_LIB"
    compile_shooting "$SHOOTING_LIB"
    build_ssp
}

# The wheel (harness + both FMUs as package data) into dist/.
build_wheel() {
    rm -f dist/chaplygin_sleigh-*.whl
    .venv/bin/python -m pip wheel --quiet --no-deps -w dist . >&2
    log "wrote $(ls dist/chaplygin_sleigh-*.whl)"
}

# The documentation site (mkdocs.yml) into build/site/, every warning an error.
build_docs() {
    if [ ! -f .venv/.installed-docs ] || [ pyproject.toml -nt .venv/.installed-docs ]; then
        log "installing the documentation tools (the docs extra)"
        .venv/bin/python -m pip install --quiet -e '.[test,docs]'
        touch .venv/.installed-docs
    fi
    .venv/bin/mkdocs build --strict --quiet
    log "wrote build/site/index.html (API reference: build/site/api.html)"
}

# apt-get update once per ./build.sh run (the test stage may install three packages).
APT_UPDATED=
apt_update_once() {
    [ -n "$APT_UPDATED" ] && return 0
    apt-get update -qq && APT_UPDATED=1
}

# The Rust fmi crate's check of every model description (tests/helpers/fmi_crate.py) runs
# when cargo is installed; its fmi-sys runs bindgen, which loads libclang and needs clang's
# own headers (stddef.h, from libclang-common-N-dev: libclang1 alone does not bring them, and
# the check was then skipped with "'stddef.h' file not found").  The clang package brings
# both; ./build.sh fuzz installs it anyway.
ensure_libclang_for_cargo() {
    command -v cargo >/dev/null || [ -x "$HOME/.cargo/bin/cargo" ] || return 0
    if ! ldconfig -p 2>/dev/null | grep -q 'libclang\(-[0-9.]*\)\?\.so' \
            || ! compgen -G '/usr/lib/llvm-*/lib/clang/*/include/stddef.h' >/dev/null; then
        log "installing clang from Debian's packages (libclang and its headers, for the Rust fmi crate's check)"
        { apt_update_once && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
            --no-install-recommends clang libclang1 >/dev/null; } || log "clang not installed: that check is skipped"
    fi
}

# The Rust fmi crate's checker (tests/helpers/fmi_crate_check), built once by cargo into
# build/fmi-crate-check: started here in the background, at the lowest priority, while the
# suite runs (the first build is ~7 CPU-min, ~160 crates; later ones are no-ops). The test's
# own `cargo build` (tests/helpers/fmi_crate.py) waits for cargo's lock on that folder, so it
# uses what this built; a build still running when pytest ends is stopped (cargo resumes it).
FMI_CRATE_BUILD=
start_fmi_crate_build() {
    local cargo
    cargo=$(command -v cargo || echo "$HOME/.cargo/bin/cargo")
    [ -x "$cargo" ] || return 0
    mkdir -p build
    setsid nice -n 19 "$cargo" build --release --locked --quiet \
        --manifest-path tests/helpers/fmi_crate_check/Cargo.toml \
        --target-dir build/fmi-crate-check >build/fmi-crate-check.log 2>&1 &
    FMI_CRATE_BUILD=$!
    trap 'stop_fmi_crate_build' EXIT
}
stop_fmi_crate_build() {
    [ -n "$FMI_CRATE_BUILD" ] || return 0
    kill -- "-$FMI_CRATE_BUILD" 2>/dev/null || true
}

# Ecos (the ecospy wheel, tests/test_ecos.py) links Debian's oneTBB runtime.
ensure_libtbb_for_ecos() {
    ldconfig -p 2>/dev/null | grep -q 'libtbb\.so\.12' && return 0
    log "installing libtbb12 from Debian's packages (for Ecos's check of the SSP archives)"
    { apt_update_once && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends libtbb12 >/dev/null; } || log "libtbb12 not installed: the Ecos check is skipped"
}

# The report pages' browser test (tests/helpers/browser.py) drives Debian's chromium through
# Playwright (whose own browser downloads are never used).
ensure_chromium() {
    [ -x /usr/bin/chromium ] && return 0
    log "installing chromium from Debian's packages (the report pages' browser test)"
    { apt_update_once && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends chromium >/dev/null; } || log "chromium not installed: the browser test is skipped"
}

# ------------------------------------------------------------- sanitizers

SAN_FLAGS=(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -g -O1)

build_sanitized() {
    compile build/sanitize/linux64/ChaplyginSleigh.so "${SAN_FLAGS[@]}"
    pack_fmu2 build/sanitize/linux64/ChaplyginSleigh.so build/sanitize/ChaplyginSleigh.fmu
    compile_sources build/sanitize/x86_64-linux/ChaplyginSleigh.so "${SOURCES3[@]}" -- "${SAN_FLAGS[@]}"
    pack_fmu3 build/sanitize/x86_64-linux/ChaplyginSleigh.so build/sanitize/ChaplyginSleigh-fmi3.fmu
    compile_controller build/sanitize/ctrl/linux64/SleighController.so "${SAN_FLAGS[@]}"
    pack_ctrl2 build/sanitize/ctrl/linux64/SleighController.so build/sanitize/SleighController.fmu
    compile_sources build/sanitize/ctrl/x86_64-linux/SleighController.so "${CTRL_SOURCES3[@]}" -- "${SAN_FLAGS[@]}"
    pack_ctrl3 build/sanitize/ctrl/x86_64-linux/SleighController.so build/sanitize/SleighController-fmi3.fmu
    compile_master build/sanitize/master/sleigh_master.so "${SAN_FLAGS[@]}"
    compile_shooting build/sanitize/shooting/sleigh_shooting.so "${SAN_FLAGS[@]}"
}

run_sanitized_tests() {
    local asan cxx
    asan=$("$CC" -print-file-name=libasan.so)
    if [ ! -e "$asan" ]; then
        log "no ASan runtime for $CC ($asan)"; exit 1
    fi
    # libstdc++ too: ASan must see __cxa_throw before any C++ extension
    # module (matplotlib's) loads, or it aborts on the first C++ exception.
    cxx=$("$CC" -print-file-name=libstdc++.so.6)
    log "the test suite against the sanitized FMUs (LD_PRELOAD=$asan)"
    # The whole test suite, every FMU it loads being the sanitized one.
    # PYTHONMALLOC=malloc puts the host's buffers (ctypes arrays) under ASan
    # too, so an FMU writing past them is caught.  Python's own allocations
    # are not leak-checked (it frees little at exit); every sanitizer
    # finding in the FMU aborts the run.
    SLEIGH_FMU=$PWD/build/sanitize/ChaplyginSleigh.fmu \
    SLEIGH_FMU3=$PWD/build/sanitize/ChaplyginSleigh-fmi3.fmu \
    SLEIGH_CTRL_FMU=$PWD/build/sanitize/SleighController.fmu \
    SLEIGH_CTRL_FMU3=$PWD/build/sanitize/SleighController-fmi3.fmu \
    SLEIGH_MASTER_LIB=$PWD/build/sanitize/master/sleigh_master.so \
    SLEIGH_SHOOTING_LIB=$PWD/build/sanitize/shooting/sleigh_shooting.so \
    SLEIGH_SANITIZED=1 PYTHONMALLOC=malloc \
    ASAN_OPTIONS=detect_leaks=0:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1 \
    UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    LD_PRELOAD="$asan $cxx" \
        .venv/bin/python -m pytest -p no:cacheprovider tests "$@"
}

# --------------------------------------------------------------- valgrind

# memcheck NAME DRIVER LIBRARY [MORE...]: run a C host under valgrind; fail on any
# error or on memory definitely or indirectly lost.
memcheck() {
    local name=$1 driver=$2 library=$3 status=0
    local more=("${@:4}")
    valgrind --tool=memcheck --error-exitcode=99 --leak-check=full \
        --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
        --track-origins=yes --log-file="build/valgrind/$name.txt" \
        "$driver" "$library" "${more[@]}" || status=$?
    grep -E "ERROR SUMMARY|definitely lost|indirectly lost|All heap blocks" \
        "build/valgrind/$name.txt" | sed "s/^==[0-9]*== */[valgrind $name] /" >&2
    if [ "$status" -ne 0 ]; then
        log "valgrind memcheck of $name failed (exit $status); see build/valgrind/$name.txt"
        cat "build/valgrind/$name.txt" >&2
        exit 1
    fi
}

run_valgrind() {
    if ! command -v valgrind >/dev/null; then
        log "installing valgrind"
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind >/dev/null
    fi
    compile build/valgrind/fmi2/ChaplyginSleigh.so -g
    compile_sources build/valgrind/fmi3/ChaplyginSleigh.so "${SOURCES3[@]}" -- -g
    local driver_flags=(-std=c99 -O1 -g -Wall -Wextra -Wpedantic -Werror -I"$(fmi_headers)" "${FMU_INCLUDES[@]}")
    "$CC" "${driver_flags[@]}" -o build/valgrind/fmu_driver tests/c/fmu_driver.c -ldl -lm
    "$CC" "${driver_flags[@]}" -o build/valgrind/fmu3_driver tests/c/fmu3_driver.c -ldl -lm
    log "valgrind memcheck: closed loop, FMU state and serialisation, model exchange, reset, bad input"
    memcheck fmi2 build/valgrind/fmu_driver build/valgrind/fmi2/ChaplyginSleigh.so
    memcheck fmi3 build/valgrind/fmu3_driver build/valgrind/fmi3/ChaplyginSleigh.so
    # The controller FMU (issue 12): the turn's law over 20 000 steps, FMU states, reset.
    compile_controller build/valgrind/ctrl2/SleighController.so -g
    compile_sources build/valgrind/ctrl3/SleighController.so "${CTRL_SOURCES3[@]}" -- -g
    "$CC" "${driver_flags[@]}" -o build/valgrind/controller_driver tests/c/controller_driver.c -ldl -lm
    "$CC" "${driver_flags[@]}" -DCONTROLLER_FMI3 -o build/valgrind/controller3_driver tests/c/controller_driver.c -ldl -lm
    memcheck controller-fmi2 build/valgrind/controller_driver build/valgrind/ctrl2/SleighController.so
    memcheck controller-fmi3 build/valgrind/controller3_driver build/valgrind/ctrl3/SleighController.so
    # The native master: N FMI 2.0 / 3.0 instances over a connection list in one call.
    compile_master build/valgrind/master/sleigh_master.so -g
    "$CC" "${driver_flags[@]}" -Iharness/native -o build/valgrind/master_driver tests/c/master_driver.c -ldl -lm
    memcheck native-master build/valgrind/master_driver build/valgrind/fmi2/ChaplyginSleigh.so \
        build/valgrind/ctrl2/SleighController.so build/valgrind/master/sleigh_master.so \
        build/valgrind/fmi3/ChaplyginSleigh.so
    # The shooting kernel (issue 20): period maps, a sampled period, failing runs, bad arguments.
    compile_shooting build/valgrind/shooting/sleigh_shooting.so -g
    "$CC" "${driver_flags[@]}" -Iharness/native -o build/valgrind/shooting_driver tests/c/shooting_driver.c -ldl -lm
    memcheck shooting-kernel build/valgrind/shooting_driver build/valgrind/fmi2/ChaplyginSleigh.so \
        build/valgrind/shooting/sleigh_shooting.so
}

# ---------------------------------------------------------------- fuzzing

ensure_clang() {
    local probe='int LLVMFuzzerTestOneInput(const char *d, unsigned long n) { return (int)(n && d); }'
    if command -v clang >/dev/null && echo "$probe" |
        clang -fsanitize=fuzzer,address -x c - -o /dev/null 2>/dev/null; then return 0; fi
    log "installing clang, its libFuzzer runtime and llvm-cov from Debian's packages"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-rt-14-dev llvm >/dev/null
}

# fuzz_coverage NAME SOURCE...: line and function coverage, per file, of the
# FMU's sources by the corpus the campaign left in build/fuzz/NAME/corpus (a
# separate, instrumented, sanitizer-free build).
fuzz_coverage() {
    local name=$1; shift
    local dir=build/fuzz/$name profdata cov
    profdata=$(command -v llvm-profdata || command -v llvm-profdata-14 || true)
    cov=$(command -v llvm-cov || command -v llvm-cov-14 || true)
    if [ -z "$profdata" ] || [ -z "$cov" ]; then
        log "no llvm-profdata/llvm-cov: coverage report skipped"; return 0
    fi
    clang -std=c99 -O0 -g -fprofile-instr-generate -fcoverage-mapping -fsanitize=fuzzer \
        -DMAX_STEPS_PER_DO_STEP=20000L -I"$(fmi_headers)" "${FMU_INCLUDES[@]}" \
        -o "$dir/cov_fuzzer" "fuzz/$name.c" "$@" -lm
    rm -f "$dir"/cov-*.profraw
    LLVM_PROFILE_FILE="$dir/cov-%p.profraw" "$dir/cov_fuzzer" -runs=0 "$dir/corpus" >/dev/null 2>&1 || true
    "$profdata" merge -sparse "$dir"/cov-*.profraw -o "$dir/cov.profdata"
    log "coverage of the FMU's sources by the $name corpus:"
    "$cov" report "$dir/cov_fuzzer" -instr-profile="$dir/cov.profdata" "$@" | tee "$dir/coverage.txt" >&2
    "$cov" show "$dir/cov_fuzzer" -instr-profile="$dir/cov.profdata" \
        -format=text -show-line-counts-or-regions "$@" > "$dir/coverage-lines.txt"
}

# fuzz_one NAME SECONDS CORPUS SOURCE...: a libFuzzer campaign of fuzz/NAME.c
# over the FMU's SOURCEs from the committed seeds in CORPUS.
fuzz_one() {
    local name=$1 seconds=$2 seeds=$3; shift 3
    local dir=build/fuzz/$name out=build/fuzz/$name/fuzzer newest
    mkdir -p "$dir"
    newest=$(ls -t "$@" "${HEADERS[@]}" "${CTRL_HEADERS[@]}" "fuzz/$name.c" fuzz/fuzz_input.h fuzz/fuzz_reader.h fuzz/fuzz_states.h build.sh | head -n 1)
    if [ ! -f "$out" ] || [ "$newest" -nt "$out" ]; then
        log "compiling $out"
        clang -std=c99 -g -O1 -Wall -Wextra -Werror -fno-omit-frame-pointer \
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
            -DMAX_STEPS_PER_DO_STEP=20000L \
            -I"$(fmi_headers)" "${FMU_INCLUDES[@]}" -o "$out" "fuzz/$name.c" "$@" -lm
    fi
    # Work on a copy of the committed seeds: new finds stay in build/.
    rm -rf "$dir/corpus" && mkdir -p "$dir/corpus" "$dir/artifacts"
    cp "$seeds"/* "$dir/corpus/"
    log "fuzzing $name for ${seconds} s"
    UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 \
        "$out" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
        -print_final_stats=1 -artifact_prefix="$dir/artifacts/" \
        "$dir/corpus" 2>&1 | tee "$dir/log.txt" | grep -E '^(#[0-9]+ +(INITED|DONE|pulse)|stat::|==|SUMMARY|.*runtime error)' || true
    local status=${PIPESTATUS[0]}
    if [ "$status" -ne 0 ]; then
        log "the $name fuzzer found a problem (exit $status); see $dir/log.txt and $dir/artifacts/"
        tail -n 60 "$dir/log.txt" >&2
        exit 1
    fi
    log "fuzzing $name: no crash, hang, leak or sanitizer finding; $(ls "$dir/corpus" | wc -l) inputs in the corpus"
    fuzz_coverage "$name" "$@"
}

run_fuzz() {
    local seconds=${1:-60}
    ensure_clang
    fuzz_one fmi2_fuzzer "$seconds" fuzz/corpus "${SOURCES[@]}"
    fuzz_one fmi3_fuzzer "$seconds" fuzz/corpus3 "${SOURCES3[@]}"
    # The controller FMU's C code (issue 12): FMI 2.0 call sequences over its core and glue.
    fuzz_one controller_fuzzer "$seconds" fuzz/corpus_ctrl "${CTRL_SOURCES[@]}"
}

# ------------------------------------------------------- other platforms

WINE=""
find_wine() { WINE=$(command -v wine64 || command -v wine || ls /usr/lib/wine/wine64 2>/dev/null || true); }

ensure_cross_tools() {
    local need=()
    command -v x86_64-w64-mingw32-gcc >/dev/null || need+=(gcc-mingw-w64-x86-64)
    command -v aarch64-linux-gnu-gcc >/dev/null || need+=(gcc-aarch64-linux-gnu libc6-dev-arm64-cross)
    command -v qemu-aarch64 >/dev/null || need+=(qemu-user)
    find_wine
    [ -n "$WINE" ] || need+=(wine64)
    if [ ${#need[@]} -gt 0 ]; then
        log "installing ${need[*]} from Debian's packages"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
        find_wine
    fi
}

# PLATFORM=FILE pairs of the cross-compiled binaries of each FMU.  FMI 2.0 has names for x86
# only; for aarch64 its section 2.3 (2.0.4) says to use FMI 3.0's platform tuple.
PLANT_CROSS2=(win64=build/win64/ChaplyginSleigh.dll aarch64-linux=build/aarch64-linux-fmi2/ChaplyginSleigh.so)
PLANT_CROSS3=(x86_64-windows=build/x86_64-windows/ChaplyginSleigh.dll aarch64-linux=build/aarch64-linux/ChaplyginSleigh.so)
CTRL_CROSS2=(win64=build/ctrl/win64/SleighController.dll aarch64-linux=build/ctrl/aarch64-linux-fmi2/SleighController.so)
CTRL_CROSS3=(x86_64-windows=build/ctrl/x86_64-windows/SleighController.dll aarch64-linux=build/ctrl/aarch64-linux/SleighController.so)

# cross_compile CC OUT SOURCE... -- [flags]: a shared library for another platform.
cross_compile() {
    local cc=$1 out=$2; shift 2
    local sources=()
    while [ "$1" != "--" ]; do sources+=("$1"); shift; done
    shift
    mkdir -p "$(dirname "$out")"
    log "compiling $out"
    "$cc" -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror "$@" -I"$(fmi_headers)" "${FMU_INCLUDES[@]}" -shared \
        -o "$out" "${sources[@]}" -lm
}

# add_cross FMU NEWEST PLATFORM=FILE...: the binaries into FMU when every one is newer than
# NEWEST (the newest of its sources: built by ./build.sh cross after the last change).
add_cross() {
    local fmu=$1 newest=$2 pair; shift 2
    for pair in "$@"; do
        if [ ! -f "${pair#*=}" ] || [ "$newest" -nt "${pair#*=}" ]; then return 0; fi
    done
    .venv/bin/python fmu/tools/add_binaries.py "$fmu" "$@"
}

# The cross binaries in the dist FMUs, when they are up to date.
pack_cross_binaries() {
    local newest
    newest=$(ls -t "${COMMON_SOURCES[@]}" fmu/src/plant/fmi2_glue.c fmu/src/plant/fmi3_glue.c "${HEADERS[@]}" | head -n 1)
    add_cross "$FMU" "$newest" "${PLANT_CROSS2[@]}"
    add_cross "$FMU3" "$newest" "${PLANT_CROSS3[@]}"
}
pack_controller_cross_binaries() {
    local newest
    newest=$(ls -t "${CTRL_COMMON[@]}" "${CTRL_SOURCES[@]}" "${CTRL_SOURCES3[@]}" "${CTRL_HEADERS[@]}" | head -n 1)
    add_cross "$CTRL_FMU" "$newest" "${CTRL_CROSS2[@]}"
    add_cross "$CTRL_FMU3" "$newest" "${CTRL_CROSS3[@]}"
}

# Build the win64 (mingw-w64) and aarch64-linux binaries of both FMUs, FMI 2.0 and 3.0, run
# each in a C host for its platform (wine, qemu-user) against the linux64 run, to 1e-12: the
# plant's open loop A = 2, Omega = 1, 50 s at 0.1 s, and the turn (plant and controller in
# closed loop, 50 s at 0.05 s); then pack them.
run_cross() {
    local host_flags=(-std=c99 -O2 -Wall -Wextra -Wpedantic -Werror -I"$(fmi_headers)" "${FMU_INCLUDES[@]}")
    local win=(-D__USE_MINGW_ANSI_STDIO=1 -static-libgcc)
    local arm=(-fPIC -fvisibility=hidden)
    ensure_cross_tools
    cross_compile x86_64-w64-mingw32-gcc build/win64/ChaplyginSleigh.dll "${SOURCES[@]}" -- "${win[@]}"
    cross_compile x86_64-w64-mingw32-gcc build/x86_64-windows/ChaplyginSleigh.dll "${SOURCES3[@]}" -- "${win[@]}"
    cross_compile aarch64-linux-gnu-gcc build/aarch64-linux-fmi2/ChaplyginSleigh.so "${SOURCES[@]}" -- "${arm[@]}"
    cross_compile aarch64-linux-gnu-gcc build/aarch64-linux/ChaplyginSleigh.so "${SOURCES3[@]}" -- "${arm[@]}"
    cross_compile x86_64-w64-mingw32-gcc build/ctrl/win64/SleighController.dll "${CTRL_SOURCES[@]}" -- "${win[@]}"
    cross_compile x86_64-w64-mingw32-gcc build/ctrl/x86_64-windows/SleighController.dll "${CTRL_SOURCES3[@]}" -- "${win[@]}"
    cross_compile aarch64-linux-gnu-gcc build/ctrl/aarch64-linux-fmi2/SleighController.so "${CTRL_SOURCES[@]}" -- "${arm[@]}"
    cross_compile aarch64-linux-gnu-gcc build/ctrl/aarch64-linux/SleighController.so "${CTRL_SOURCES3[@]}" -- "${arm[@]}"
    mkdir -p build/cross
    "$CC" "${host_flags[@]}" -o build/cross/cross_host tests/c/cross_host.c -ldl
    x86_64-w64-mingw32-gcc "${host_flags[@]}" "${win[@]}" -o build/cross/cross_host.exe tests/c/cross_host.c
    aarch64-linux-gnu-gcc "${host_flags[@]}" -o build/cross/cross_host_aarch64 tests/c/cross_host.c -ldl
    log "running linux64, win64 (wine) and aarch64-linux (qemu-user): the plant's open loop and the turn"
    build/cross/cross_host 2 build/linux64/ChaplyginSleigh.so > build/cross/linux64-fmi2.txt
    build/cross/cross_host 3 build/x86_64-linux/ChaplyginSleigh.so > build/cross/linux64-fmi3.txt
    build/cross/cross_host turn 2 build/linux64/ChaplyginSleigh.so build/ctrl/linux64/SleighController.so \
        > build/cross/linux64-turn2.txt
    build/cross/cross_host turn 3 build/x86_64-linux/ChaplyginSleigh.so build/ctrl/x86_64-linux/SleighController.so \
        > build/cross/linux64-turn3.txt
    # The wine prefix lives outside the source tree: its dosdevices/z: is a link to /, and
    # setuptools' file discovery (pip install -e ., pip wheel .) would walk the whole disk.
    local prefix="${XDG_CACHE_HOME:-$HOME/.cache}/sleigh-wineprefix"
    mkdir -p "$(dirname "$prefix")"
    local wine_env=(env WINEDEBUG=-all WINEPREFIX="$prefix")
    (cd build/win64 && "${wine_env[@]}" "$WINE" ../cross/cross_host.exe 2 ChaplyginSleigh.dll) \
        > build/cross/win64-fmi2.txt 2> build/cross/wine.log
    (cd build/x86_64-windows && "${wine_env[@]}" "$WINE" ../cross/cross_host.exe 3 ChaplyginSleigh.dll) \
        > build/cross/win64-fmi3.txt 2>> build/cross/wine.log
    (cd build && "${wine_env[@]}" "$WINE" cross/cross_host.exe turn 2 win64/ChaplyginSleigh.dll \
        ctrl/win64/SleighController.dll) > build/cross/win64-turn2.txt 2>> build/cross/wine.log
    (cd build && "${wine_env[@]}" "$WINE" cross/cross_host.exe turn 3 x86_64-windows/ChaplyginSleigh.dll \
        ctrl/x86_64-windows/SleighController.dll) > build/cross/win64-turn3.txt 2>> build/cross/wine.log
    local qemu=(qemu-aarch64 -L /usr/aarch64-linux-gnu build/cross/cross_host_aarch64)
    "${qemu[@]}" 2 build/aarch64-linux-fmi2/ChaplyginSleigh.so > build/cross/aarch64-fmi2.txt
    "${qemu[@]}" 3 build/aarch64-linux/ChaplyginSleigh.so > build/cross/aarch64-fmi3.txt
    "${qemu[@]}" turn 2 build/aarch64-linux-fmi2/ChaplyginSleigh.so build/ctrl/aarch64-linux-fmi2/SleighController.so \
        > build/cross/aarch64-turn2.txt
    "${qemu[@]}" turn 3 build/aarch64-linux/ChaplyginSleigh.so build/ctrl/aarch64-linux/SleighController.so \
        > build/cross/aarch64-turn3.txt
    .venv/bin/python - <<'PY'
import sys
import numpy as np
open_loop, turn = (501, 8), (1001, 12)
runs = [("win64, FMI 2.0, open loop", "win64-fmi2", "linux64-fmi2", open_loop),
        ("x86_64-windows, FMI 3.0, open loop", "win64-fmi3", "linux64-fmi3", open_loop),
        ("aarch64-linux, FMI 2.0, open loop", "aarch64-fmi2", "linux64-fmi2", open_loop),
        ("aarch64-linux, FMI 3.0, open loop", "aarch64-fmi3", "linux64-fmi3", open_loop),
        ("win64, FMI 2.0, turn", "win64-turn2", "linux64-turn2", turn),
        ("x86_64-windows, FMI 3.0, turn", "win64-turn3", "linux64-turn3", turn),
        ("aarch64-linux, FMI 2.0, turn", "aarch64-turn2", "linux64-turn2", turn),
        ("aarch64-linux, FMI 3.0, turn", "aarch64-turn3", "linux64-turn3", turn)]
bad = False
for label, run, ref, shape in runs:
    a, b = (np.loadtxt(f"build/cross/{n}.txt", ndmin=2) for n in (run, ref))
    if a.shape != b.shape or a.shape != shape:
        print(f"[cross] {label}: {a.shape} rows against {b.shape}", file=sys.stderr); bad = True; continue
    d = float(np.max(np.abs(a - b)))
    print(f"[cross] {label}: largest difference from linux64 {d:.3g} ({shape[0]} points x {shape[1] - 1} signals)",
          file=sys.stderr)
    bad |= not d <= 1e-12
sys.exit(1 if bad else 0)
PY
    pack_cross_binaries
    pack_controller_cross_binaries
    for fmu in "$FMU" "$FMU3" "$CTRL_FMU"; do
        if ! cmp -s "$fmu" "harness/data/$(basename "$fmu")"; then cp "$fmu" "harness/data/$(basename "$fmu")"; fi
    done
    build_ssp
    log "packed: $FMU, $CTRL_FMU (linux64, win64, aarch64-linux), $FMU3, $CTRL_FMU3 (x86_64-linux, x86_64-windows, aarch64-linux), $SSP"
}

clean() {
    # Build outputs only: build/, dist/ and what build_fmu copies into harness/data/ (the
    # FMUs, the native master, an SSP); a file there that git tracks (the regression
    # references, anything committed) stays.
    local targets=() path
    for path in build dist; do
        if [[ -e $path ]]; then targets+=("$path/"); fi
    done
    for path in harness/data/*.fmu harness/data/*.so harness/data/*.ssp; do
        [[ -e $path ]] || continue
        if git ls-files --error-unmatch -- "$path" >/dev/null 2>&1; then continue; fi
        targets+=("$path")
    done
    if ((${#targets[@]} == 0)); then
        echo "clean: nothing to remove (no build/, dist/ or built package data in harness/data/)"
        return
    fi
    echo "clean: removing ${targets[*]} (.venv and the committed files of harness/data/ stay)"
    rm -rf -- "${targets[@]}"
}

main() {
    local command=${1:-build}
    case "$command" in
        build) setup_venv; build_fmu ;;
        reproduce) setup_venv; build_fmu; shift || true; .venv/bin/sleigh reproduce "$@" ;;
        test) setup_venv; build_fmu; ensure_libclang_for_cargo; start_fmi_crate_build; ensure_libtbb_for_ecos; ensure_chromium; shift || true; .venv/bin/python -m pytest tests "$@" ;;
        bench) setup_venv; build_fmu; shift || true; .venv/bin/sleigh bench "$@" ;;
        wheel) setup_venv; build_fmu; build_wheel ;;
        docs) setup_venv; build_docs ;;
        sanitize) setup_venv; build_sanitized; ensure_libclang_for_cargo; start_fmi_crate_build; shift || true; run_sanitized_tests "$@" ;;
        valgrind) setup_venv; run_valgrind ;;
        fuzz) setup_venv; shift || true; run_fuzz "$@" ;;
        cross) setup_venv; build_fmu; run_cross ;;
        clean) clean ;;
        *) echo "usage: ./build.sh [build|reproduce|test|bench|wheel|docs|sanitize|valgrind|fuzz [seconds]|cross|clean]" >&2; exit 2 ;;
    esac
}

main "$@"
