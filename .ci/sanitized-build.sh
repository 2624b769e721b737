# Sourced by .ci/memcheck and .ci/fuzz: build ld19._native and behaviours._kernels with AddressSanitizer +
# UndefinedBehaviorSanitizer into temporary copies of the packages and export the environment that makes Python
# import them.
# Needs: $here (the repository root), $python (an interpreter with ld19's dependencies). Sets: $tmp (removed on exit).

cc="${CC:-gcc}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/ld19-sanitized.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

cp -r "$here/src/ld19" "$tmp/ld19"
rm -f "$tmp"/ld19/_native*.so "$tmp"/ld19/_native*.pyd
cp -r "$here/src/behaviours" "$tmp/behaviours"
rm -f "$tmp"/behaviours/_kernels*.so "$tmp"/behaviours/_kernels*.pyd

read -r py_inc np_inc ext_suffix < <("$python" -c '
import sysconfig, numpy
print(sysconfig.get_paths()["include"], numpy.get_include(), sysconfig.get_config_var("EXT_SUFFIX"))')

sanitize="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
echo "sanitized build: ld19._native with $sanitize"
# shellcheck disable=SC2086
"$cc" -shared -fPIC -O1 -g $sanitize -Wall -Wextra -Werror \
    -ffp-contract=off -I"$py_inc" -I"$np_inc" "$here"/src/ld19/_bind/*.c "$here"/src/ld19/_c/*.c \
    -o "$tmp/ld19/_native$ext_suffix"
echo "sanitized build: behaviours._kernels with $sanitize"
# shellcheck disable=SC2086
"$cc" -shared -fPIC -O1 -g $sanitize -Wall -Wextra -Werror \
    -ffp-contract=off -I"$py_inc" -I"$np_inc" "$here"/src/behaviours/_c/*.c -o "$tmp/behaviours/_kernels$ext_suffix"

# The interpreter is not sanitized: preload the runtimes. Leaks are CPython's business, not checked.
export LD_PRELOAD="$("$cc" -print-file-name=libasan.so):$("$cc" -print-file-name=libubsan.so)"
export ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:abort_on_error=0:exitcode=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export PYTHONMALLOC=malloc # let ASan see every Python allocation (bytes objects, buffers)
export PYTHONPATH="$tmp${PYTHONPATH:+:$PYTHONPATH}"
export LD19_REQUIRE_C=1

"$python" -c '
import sys, ld19, ld19._native as n, behaviours._kernels as k
assert n.__file__.startswith(sys.argv[1]), f"not the sanitized build: {n.__file__}"
assert k.__file__.startswith(sys.argv[1]), f"not the sanitized build: {k.__file__}"
assert "c" in ld19.BACKENDS
print("sanitized build: imported", n.__file__, k.__file__)' "$tmp"
