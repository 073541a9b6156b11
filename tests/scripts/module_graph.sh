#!/usr/bin/env bash
# The module graph of the library has no cycle. A module is a folder of src/ or of
# include/exorehab/ (lip, planning, ..., common); module A depends on module B when a file of A
# includes "exorehab/B/..." (or a private header "B/..." of src/). The graph is printed, and a
# cycle, if any, is printed with the include lines that make each of its edges; the script then
# fails. It first checks itself on a small tree with a planted cycle.
#
#   tests/scripts/module_graph.sh [SOURCE_DIR]     (default: EXOREHAB_SOURCE_DIR, else the repo)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="${1:-${EXOREHAB_SOURCE_DIR:-$here/../..}}"
python=/usr/bin/python3

check_graph() {
  "$python" - "$1" <<'EOF'
import os, re, sys

root = sys.argv[1]
include = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
src_modules = {d for d in os.listdir(os.path.join(root, "src"))
               if os.path.isdir(os.path.join(root, "src", d))}

def module_of(path):
    """Module of a file given relative to root, or None outside src/ and include/exorehab/."""
    parts = path.split(os.sep)
    if len(parts) >= 3 and parts[0] == "src":
        return parts[1]
    if len(parts) >= 4 and parts[0] == "include" and parts[1] == "exorehab":
        return parts[2]
    return None

def included_module(target):
    parts = target.split("/")
    if len(parts) >= 3 and parts[0] == "exorehab":
        return parts[1]
    if len(parts) >= 2 and parts[0] in src_modules:  # a private header of src/
        return parts[0]
    return None

edges = {}  # module -> {dependency: [evidence, ...]}
for top in ("src", os.path.join("include", "exorehab")):
    for directory, _, files in os.walk(os.path.join(root, top)):
        for name in sorted(files):
            if not name.endswith((".hpp", ".cpp", ".h", ".cc")):
                continue
            path = os.path.relpath(os.path.join(directory, name), root)
            source = module_of(path)
            if source is None:
                continue
            edges.setdefault(source, {})
            with open(os.path.join(root, path), encoding="utf-8") as f:
                for number, line in enumerate(f, start=1):
                    match = include.match(line)
                    if not match:
                        continue
                    target = included_module(match.group(1))
                    if target is None or target == source:
                        continue
                    edges[source].setdefault(target, []).append(
                        f"{path}:{number}: #include \"{match.group(1)}\"")
                    edges.setdefault(target, {})

print("module graph (module -> the modules it includes):")
for module in sorted(edges):
    print(f"  {module:10s} -> {', '.join(sorted(edges[module])) or '(nothing)'}")

# Depth-first search; a grey node met again closes a cycle.
WHITE, GREY, BLACK = 0, 1, 2
colour = {m: WHITE for m in edges}
stack = []
cycle = None

def visit(module):
    global cycle
    colour[module] = GREY
    stack.append(module)
    for dependency in sorted(edges[module]):
        if cycle is not None:
            return
        if colour[dependency] == GREY:
            cycle = stack[stack.index(dependency):] + [dependency]
            return
        if colour[dependency] == WHITE:
            visit(dependency)
    stack.pop()
    colour[module] = BLACK

for module in sorted(edges):
    if colour[module] == WHITE and cycle is None:
        visit(module)

if cycle is None:
    print("no cycle")
    sys.exit(0)
print("CYCLE: " + " -> ".join(cycle))
for a, b in zip(cycle, cycle[1:]):
    print(f"  {a} -> {b}:")
    for evidence in edges[a][b]:
        print(f"    {evidence}")
sys.exit(1)
EOF
}

# Self-check: a tree whose modules a -> b -> c -> a must be refused, naming the cycle.
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$scratch/src/a" "$scratch/src/b" "$scratch/include/exorehab/c"
printf '#include "exorehab/b/b.hpp"\n' >"$scratch/src/a/a.cpp"
printf '#include "exorehab/c/c.hpp"\n' >"$scratch/src/b/b.cpp"
printf '#include "a/private.hpp"\n' >"$scratch/include/exorehab/c/c.hpp"
if check_graph "$scratch" >"$scratch/out.txt"; then
  echo "module_graph.sh: the planted cycle a -> b -> c -> a was not found:"
  cat "$scratch/out.txt"
  exit 1
fi
grep -q "CYCLE: a -> b -> c -> a" "$scratch/out.txt" || {
  echo "module_graph.sh: the planted cycle was not printed:"
  cat "$scratch/out.txt"
  exit 1
}

check_graph "$root"
