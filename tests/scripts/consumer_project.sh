#!/usr/bin/env bash
# exorehab::core from another project: install, find_package(exorehab), link, solve one problem.
# The installed package must bring Eigen only: no MuJoCo, yaml-cpp or nlohmann-json.
set -euo pipefail

source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the exorehab sources}"
build_dir="${EXOREHAB_BUILD_DIR:?EXOREHAB_BUILD_DIR must point to a built exorehab tree}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
forbidden='mujoco|yaml|nlohmann|json|CLI11|ipopt|benchmark'

cmake --install "$build_dir" --prefix "$prefix" >"$work/install.log"

config="$(find "$prefix" -name exorehabConfig.cmake)"
[ -n "$config" ] || { echo "no exorehabConfig.cmake installed under $prefix" >&2; exit 1; }
if grep -Eil "$forbidden" "$(dirname "$config")"/*.cmake; then
  echo "the installed package config mentions a non-core dependency (files above)" >&2
  exit 1
fi

# Every installed header must compile with what exorehab::core alone brings (Eigen).
headers="$work/all_headers.cpp"
(cd "$prefix/include" && find exorehab -name '*.hpp' | sort | sed 's/.*/#include "&"/') >"$headers"
[ -s "$headers" ] || { echo "no headers installed under $prefix/include" >&2; exit 1; }

# Same compiler as the exorehab build, so that the static library links.
compiler="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build_dir/CMakeCache.txt")"
cmake -S "$source_dir/examples/consumer" -B "$work/build" -G "Unix Makefiles" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  ${compiler:+-DCMAKE_CXX_COMPILER="$compiler"} \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DEXOREHAB_CONSUMER_HEADER_CHECK="$headers" \
  >"$work/configure.log" ||
  { cat "$work/configure.log" >&2; exit 1; }
cmake --build "$work/build" -j 2 >"$work/build.log" || { cat "$work/build.log" >&2; exit 1; }

link_line="$work/build/CMakeFiles/app.dir/link.txt"
if grep -Ei "$forbidden" "$link_line"; then
  echo "the consumer links a non-core library (line above)" >&2
  exit 1
fi
if readelf -d "$work/build/app" | grep NEEDED | grep -Ei "$forbidden"; then
  echo "the consumer depends on a non-core shared library (line above)" >&2
  exit 1
fi

output="$("$work/build/app")"
echo "$output"
grep -Eq '^status: (granted|overridden)$' <<<"$output" ||
  { echo "unexpected status from the consumer" >&2; exit 1; }
/usr/bin/python3 - "$output" <<'EOF'
import re, sys
m = re.search(r"^end CoM: (\S+) (\S+) m$", sys.argv[1], re.M)
assert m, "no end state printed"
cx, cy = float(m.group(1)), float(m.group(2))
assert abs(cx - 0.1) < 1e-5 and abs(cy) < 1e-5, (cx, cy)  # reaches x_f = (0.1, 0)
EOF
echo "consumer_project: ok"
