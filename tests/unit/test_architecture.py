"""The library's architecture, checked on its source (``ast``, nothing imported):

(a) no import circle among the library's modules (module- and function-level
    imports both count; imports under ``if TYPE_CHECKING:`` never run and do not);
(b) no private name (``_x``) imported from another module, and a private module
    imported only from inside its own package;
(c) the science modules never import the pipeline's plumbing (``actiondecomp.pipeline``);
(d) code, docs and tests say what a thing is and where a fact comes from, not how
    the work on it was organised (tracker numbers, task statements, who wrote what);
(e) no module only re-exports another module's names (a module that holds nothing but
    imports, or a package whose ``__init__`` only imports from outside the package
    and has no module of its own);
(f) every constant (a module-level UPPER_CASE name bound to a literal) is defined in
    one module only: a second module binding the same name to the same value
    should import it instead;
(g) the workflow's steps are found by name: every script of ``workflow/scripts/``
    is run by a rule of its name (``<rule>.py``; a script that several rules share,
    as the decomposition's passes do, by one of them), and every rule's script is there;
(h) figures have one style and one saver: only ``actiondecomp.plotting`` calls
    ``savefig`` or sets a seaborn style or an SVG hash salt;
(i) no jitted (numba) function takes more than MAX_JIT_ARGUMENTS arguments: the
    compiled kernels pass records (namedtuples), not long positional lists;
(j) every module of the library is reached from what users run: ``import
    actiondecomp`` (its lazy names included), the workflow (Snakefile, rules,
    scripts), the command-line entry points and ``python -m`` commands of the
    Makefile; a module only tests or benchmarks import belongs in benchmarks/ (or
    nowhere);
(k) every pass of the decomposition (workflow/rules/decompose.smk, all but the merge of
    its tables) runs one workflow script, which makes one library call for it
    (`actiondecomp.chunked.run_pass`): what a pass does is the library's;
(j) the workflow reads its config once: the Snakefile and the rules name ``config``
    only where common.smk hands it to ``load_study`` (every other value is read off
    the StudyConfig it returns), and read no manifest themselves (load_study read it);
(k) the study's classes are given to trials in one place
    (``actiondecomp.populations``, through ``actiondecomp.pipeline.read_study_table``
    and the decomposition table's merge): no workflow script calls
    ``apply_populations`` and no rule hands the classes to the import.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SRC = REPO / "src"
PACKAGE = "actiondecomp"
PIPELINE = ("actiondecomp.pipeline",)
# the modules allowed to use the pipeline: the pipeline itself and the command line
NOT_SCIENCE = (*PIPELINE, "actiondecomp.cli")



@dataclass(frozen=True)
class Import:
    module: str   # the importing module
    target: str   # the module imported (absolute name)
    names: tuple[str, ...]  # names taken from it by ``from target import ...`` (empty for ``import``)
    line: int

    def where(self) -> str:
        return f"{self.module}:{self.line}"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def library_modules() -> dict[str, Path]:
    """{dotted name: file} of every module and package of the library."""
    return {module_name(p): p for p in sorted((SRC / PACKAGE).rglob("*.py"))}


def _type_checking_block(node: ast.AST) -> bool:
    test = node.test if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _import_nodes(tree: ast.AST):
    """Every Import/ImportFrom node, at any depth, except those under ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        children = list(ast.iter_child_nodes(node))
        if _type_checking_block(node):
            children = list(node.orelse)
        stack.extend(children)


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """Absolute name of the module ``from ... import`` reads from."""
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports() -> list[Import]:
    """Every import statement of the library, targets resolved to absolute names; ``from
    pkg import sub`` of a submodule counts as an import of ``pkg.sub``."""
    modules = library_modules()
    out = []
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in _import_nodes(tree):
            if isinstance(node, ast.Import):
                out += [Import(name, alias.name, (), node.lineno) for alias in node.names]
                continue
            target = _resolve(name, is_package, node)
            plain = []
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in modules:
                    out.append(Import(name, sub, (), node.lineno))
                else:
                    plain.append(alias.name)
            if plain or not node.names:
                out.append(Import(name, target, tuple(plain), node.lineno))
    return out


def import_graph() -> dict[str, set[str]]:
    """{module: library modules it imports}."""
    modules = library_modules()
    graph = {m: set() for m in modules}
    for imp in imports():
        if imp.target in modules and imp.target != imp.module:
            graph[imp.module].add(imp.target)
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (a, b, ..., a) per strongly connected component of more than one module
    (Tarjan's algorithm, iterative so deep graphs do not hit the recursion limit)."""
    index, low, on_stack, stack, comps = {}, {}, set(), [], []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    m = stack.pop()
                    on_stack.discard(m)
                    comp.append(m)
                    if m == node:
                        break
                if len(comp) > 1:
                    comps.append(set(comp))
    return [_cycle_in(graph, comp) for comp in comps]


def _cycle_in(graph: dict[str, set[str]], comp: set[str]) -> list[str]:
    """A shortest path start -> ... -> start inside one strongly connected component."""
    start = min(comp)
    prev, frontier = {start: None}, [start]
    while frontier:
        nxt = []
        for node in frontier:
            for child in sorted(graph[node] & comp):
                if child == start:
                    path = [node]
                    while prev[path[-1]] is not None:
                        path.append(prev[path[-1]])
                    return [start, *reversed(path[:-1]), start] if len(path) > 1 else [start, node, start]
                if child not in prev:
                    prev[child] = node
                    nxt.append(child)
        frontier = nxt
    return sorted(comp)


def _private(part: str) -> bool:
    return part.startswith("_") and not (part.startswith("__") and part.endswith("__"))


# ------------------------------------------------------------------------- checks

def test_the_checks_see_the_library():
    graph = import_graph()
    assert f"{PACKAGE}.decompose" in graph and graph[f"{PACKAGE}.decompose"], "no imports found"
    assert import_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c", "a"]]
    assert import_cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_circle():
    cycles = import_cycles(import_graph())
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_no_private_import_across_modules():
    bad = []
    for imp in imports():
        names = [n for n in imp.names if _private(n)]
        if names:
            bad.append(f"{imp.where()}: from {imp.target} import {', '.join(names)}")
        parts = imp.target.split(".")
        for i, part in enumerate(parts):
            if _private(part):
                package = ".".join(parts[:i])
                if not (package and (imp.module == package or imp.module.startswith(package + "."))):
                    bad.append(f"{imp.where()}: imports the private module {imp.target} "
                               f"from outside {package or 'its package'}")
                break
    assert not bad, "\n".join(bad)


def test_science_modules_do_not_import_the_pipeline():
    def within(name, prefixes):
        return any(name == p or name.startswith(p + ".") for p in prefixes)

    bad = [f"{imp.where()}: imports {imp.target}" for imp in imports()
           if not within(imp.module, NOT_SCIENCE) and within(imp.target, PIPELINE)]
    assert not bad, "\n".join(bad)


# Written so that this file does not match itself.
WORDING = re.compile(r"\bissue\s+#?\d+|\bthe\s+brief\b|\bengin[e]er", re.IGNORECASE)
SKIP_DIRS = {".git", "__pycache__", ".snakemake", ".venv", ".pytest_cache", ".hypothesis", "results", "data"}
AREAS = {
    # the workflow and its tooling
    "workflow": ["Snakefile", "config.yaml", "workflow", "profiles", "Makefile", ".ci"],
    "benchmarks": ["benchmarks"],
    "tests": ["tests"],
    "src": ["src"],
    "docs": ["docs", "README.md"],
}


def text_files(roots):
    for root in map(REPO.joinpath, roots):
        files = [root] if root.is_file() else sorted(root.rglob("*")) if root.is_dir() else []
        for f in files:
            rel = f.relative_to(REPO)
            generated = any(part.endswith(".egg-info") for part in rel.parts)
            if f.is_file() and not generated and not SKIP_DIRS & set(rel.parts[:-1]) and f.stat().st_size < 2_000_000:
                try:
                    yield rel, f.read_text(encoding="utf-8")
                except UnicodeDecodeError:
                    continue  # binary (figures, captures)


@pytest.mark.parametrize("area", [
    "workflow", "benchmarks",
    "tests",
    "src",
    "docs",
])
def test_wording_names_things_not_how_the_work_was_organised(area):
    hits = [f"{rel}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)!r}"
            for rel, text in text_files(AREAS[area]) for m in WORDING.finditer(text)]
    assert not hits, "\n".join(hits)


# ------------------------------------------------------- re-exports and constants

def _body(tree: ast.Module) -> list[ast.stmt]:
    """The module's statements without its docstring."""
    body = list(tree.body)
    if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant) \
            and isinstance(body[0].value.value, str):
        body = body[1:]
    return body


def _only_imports(tree: ast.Module) -> bool:
    """True when the module's statements are imports and ``__all__`` alone (and there is one import)."""
    body = _body(tree)

    def harmless(st):
        if isinstance(st, (ast.Import, ast.ImportFrom)):
            return True
        targets = st.targets if isinstance(st, ast.Assign) else [st.target] if isinstance(st, ast.AnnAssign) else []
        return bool(targets) and all(isinstance(t, ast.Name) and t.id == "__all__" for t in targets)

    return any(isinstance(st, (ast.Import, ast.ImportFrom)) for st in body) and all(map(harmless, body))


def reexport_modules(sources: dict[str, tuple[str, bool]]) -> list[str]:
    """Modules of ``sources`` ({dotted name: (source, is_package)}) that only re-export:
    a module of nothing but imports, or a package ``__init__`` of nothing but imports, all
    from outside the package, with no module of its own in ``sources``."""
    bad = []
    for name, (source, is_package) in sources.items():
        tree = ast.parse(source)
        if not _only_imports(tree):
            continue
        if not is_package:
            bad.append(name)
            continue
        own = [m for m in sources if m.startswith(name + ".")]
        targets = [_resolve(name, True, n) if isinstance(n, ast.ImportFrom) else n.names[0].name
                   for n in _body(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]
        if not own and all(not (t == name or t.startswith(name + ".")) for t in targets):
            bad.append(name)
    return bad


CONSTANT = re.compile(r"^[A-Z][A-Z0-9_]*$")


def _literal(node: ast.AST) -> bool:
    try:
        ast.literal_eval(node)
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        return False
    return True


def constants_defined_twice(sources: dict[str, str]) -> dict[str, list[str]]:
    """{constant: modules} for every UPPER_CASE module-level name bound to the same literal
    value in more than one of ``sources`` ({dotted name: source})."""
    where: dict[tuple[str, str], list[str]] = {}
    for name, source in sources.items():
        for st in _body(ast.parse(source)):
            targets, value = ((st.targets, st.value) if isinstance(st, ast.Assign)
                              else ([st.target], st.value) if isinstance(st, ast.AnnAssign) and st.value else ([], None))
            for t in targets:
                if isinstance(t, ast.Name) and CONSTANT.match(t.id) and _literal(value):
                    where.setdefault((t.id, repr(ast.literal_eval(value))), []).append(name)
    return {k[0]: v for k, v in where.items() if len(v) > 1}


def _library_sources() -> dict[str, tuple[str, bool]]:
    return {name: (path.read_text(encoding="utf-8"), path.name == "__init__.py")
            for name, path in library_modules().items()}


def test_the_reexport_and_constant_checks_can_fail():
    shim = "\"\"\"Old home.\"\"\"\nfrom .importer.segment import cut, JumpSegment\n__all__ = ['cut']\n"
    real = "from .basis import RIDGE\n\ndef f():\n    return RIDGE\n"
    assert reexport_modules({"pkg.old": (shim, False), "pkg.new": (real, False)}) == ["pkg.old"]
    package_shim = "from ..importer.readers import read_raw\n"
    package_own = "from .c3d import read_c3d\n"
    assert reexport_modules({"pkg.readers": (package_shim, True)}) == ["pkg.readers"]
    assert reexport_modules({"pkg.readers": (package_own, True), "pkg.readers.c3d": (real, False)}) == []
    twice = {"pkg.a": "LIMIT = 1e100\nX = f()\n", "pkg.b": "LIMIT: float = 1e100\n", "pkg.c": "from .a import LIMIT\n",
             "pkg.d": "COLUMNS = ('a',)\n", "pkg.e": "COLUMNS = ('b',)\n"}
    assert constants_defined_twice(twice) == {"LIMIT": ["pkg.a", "pkg.b"]}


def test_no_module_only_reexports_another():
    bad = reexport_modules(_library_sources())
    assert not bad, "modules that only re-export another module's names: " + ", ".join(bad)


def test_every_constant_has_one_home():
    twice = constants_defined_twice({n: src for n, (src, _) in _library_sources().items()})
    assert not twice, "constants defined in several modules: " + "; ".join(
        f"{k} in {', '.join(v)}" for k, v in sorted(twice.items()))


# ------------------------------------------------------------------ the workflow

def script_mismatches(scripts: dict[str, str], files: list[str]) -> list[str]:
    """Scripts (file names in ``files``) that no rule of their name runs, and rules whose
    script is not one of ``files``."""
    users: dict[str, list[str]] = {}
    for rule, path in scripts.items():
        users.setdefault(Path(path).name, []).append(rule)
    bad = [f"rule {rule} runs {path}, which is not in workflow/scripts/"
           for rule, path in sorted(scripts.items()) if Path(path).name not in files]
    bad += [f"workflow/scripts/{name} is run by {', '.join(sorted(users[name])) if name in users else 'no rule'}, "
            f"not by a rule {name[:-3]}"
            for name in sorted(files) if name[:-3] not in users.get(name, [])]
    return bad


def test_the_rule_and_script_check_can_fail():
    rules = ('rule a:\n    script:\n        "../scripts/a.py"\n\n'
             'rule b:\n    script:\n        "../scripts/a.py"\n\nrule c:\n    output:\n        "x"\n\n'
             'rule e:\n    script:\n        "../scripts/fig_e.py"\n\nrule f:\n    script:\n'
             '        "../scripts/gone.py"\n')
    scripts = rule_scripts(rules)
    assert scripts == {"a": "../scripts/a.py", "b": "../scripts/a.py", "c": "", "e": "../scripts/fig_e.py",
                       "f": "../scripts/gone.py"}
    del scripts["c"]
    assert script_mismatches(scripts, ["a.py", "d.py", "fig_e.py"]) == [
        "rule f runs ../scripts/gone.py, which is not in workflow/scripts/",
        "workflow/scripts/d.py is run by no rule, not by a rule d",
        "workflow/scripts/fig_e.py is run by e, not by a rule fig_e",
    ]


def test_every_rule_runs_the_script_named_after_it():
    scripts = {}
    for path in sorted((REPO / "workflow" / "rules").glob("*.smk")):
        scripts.update((rule, script) for rule, script in rule_scripts(path.read_text(encoding="utf-8")).items()
                       if script)
    assert len(scripts) >= 20, f"too few rules with a script found: {sorted(scripts)}"
    files = [p.name for p in (REPO / "workflow" / "scripts").glob("*.py")]
    bad = script_mismatches(scripts, files)
    assert not bad, "\n".join(bad)


FIGURE_HOME = "actiondecomp.plotting"
# a figure saved, a seaborn style or context set, an SVG salt named
FIGURE_CALLS = re.compile(r"\.savefig\(|\baxes_style\(|\bplotting_context\(|svg\.hashsalt")


def figure_style_outside(sources: dict[str, str], home: str = FIGURE_HOME) -> list[str]:
    """``module:line`` of every `FIGURE_CALLS` match outside ``home`` in ``sources`` ({module: text})."""
    return [f"{name}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}"
            for name, text in sorted(sources.items()) if name != home for m in FIGURE_CALLS.finditer(text)]


def test_the_figure_home_check_can_fail():
    sources = {"pkg.plot": "fig.savefig(path)\n", FIGURE_HOME: "fig.savefig(tmp)\n",
               "pkg.style": "x = {'svg.hashsalt': 'a'}\nsns.axes_style('whitegrid')\n"}
    assert figure_style_outside(sources) == ["pkg.plot:1: .savefig(", "pkg.style:1: svg.hashsalt",
                                             "pkg.style:2: axes_style("]


def test_figures_are_styled_and_saved_in_one_place():
    bad = figure_style_outside({n: src for n, (src, _) in _library_sources().items()})
    assert not bad, "figure style or saving outside actiondecomp.plotting:\n" + "\n".join(bad)


# ------------------------------------------------------------------ (g) jitted arguments
MAX_JIT_ARGUMENTS = 12
JIT_DECORATORS = ("njit", "jit")


def _is_jit(decorator: ast.expr) -> bool:
    node = decorator.func if isinstance(decorator, ast.Call) else decorator
    name = node.attr if isinstance(node, ast.Attribute) else getattr(node, "id", "")
    return name in JIT_DECORATORS


def jitted_arguments(source: str) -> dict[str, int]:
    """{name: argument count} of every function of `source` decorated with numba's njit/jit."""
    out = {}
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and any(map(_is_jit, node.decorator_list)):
            a = node.args
            out[node.name] = (len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None)
                              + (a.kwarg is not None))
    return out


def test_the_jitted_argument_check_can_fail():
    wide = ", ".join(f"a{i}" for i in range(13))
    src = (f"from numba import njit\nimport numba\n@njit(cache=True)\ndef wide({wide}):\n    pass\n"
           "@numba.njit\ndef narrow(x, y):\n    pass\ndef plain(*a, **k):\n    pass\n")
    assert jitted_arguments(src) == {"wide": 13, "narrow": 2}


def test_no_jitted_function_takes_more_than_twelve_arguments():
    counts = {f"{name}.{f}": n for name, path in library_modules().items()
              for f, n in jitted_arguments(path.read_text(encoding="utf-8")).items()}
    assert f"{PACKAGE}.gaussians._kernels._rows" in counts, "the check does not see the kernels"
    wide = {k: n for k, n in counts.items() if n > MAX_JIT_ARGUMENTS}
    assert not wide, f"jitted functions with more than {MAX_JIT_ARGUMENTS} arguments (pass a record): " + ", ".join(
        f"{k} ({n})" for k, n in sorted(wide.items()))


# ------------------------------------------------------------------ (h) modules users reach
# What users run, besides ``import actiondecomp``: files that name library modules
USER_ENTRY_FILES = ("Snakefile", "Makefile", "pyproject.toml", "workflow/rules/*.smk", "workflow/scripts/**/*.py")
# Modules only a benchmark needs, with the benchmark: each stays listed only while that is
# true (the check fails once one is reached from what users run, or is gone)
BENCHMARK_ONLY = {
    f"{PACKAGE}.realism": "benchmarks/realism_check.py (the simulated cohort beside real jumps, docs/figures/realism*.png)",
}
_MODULE_NAME = re.compile(r"\b(" + PACKAGE + r"(?:\.\w+)*)")
_FROM_IMPORT = re.compile(r"from\s+(" + PACKAGE + r"[\w.]*)\s+import\s+\(?([\w\s,]+)")


def lazy_imports(sources: dict[str, tuple[str, bool]], modules) -> dict[str, set[str]]:
    """{package: submodules its lazy-name table names}: a package ``__init__``'s dict of
    name -> submodule (`actiondecomp._lazy.lazy_names`) imports each on first use."""
    out = {}
    for name, (source, is_package) in sources.items():
        if not is_package:
            continue
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.Dict) and node.values and all(
                    isinstance(v, ast.Constant) and isinstance(v.value, str) for v in node.values):
                out.setdefault(name, set()).update(
                    f"{name}.{v.value}" for v in node.values if f"{name}.{v.value}" in modules)
    return out


def named_modules(text: str, modules) -> set[str]:
    """The library modules a file outside the library names (imports, ``python -m``, entry
    points): every dotted name cut to its longest module, and ``from pkg import sub``."""
    out = set()
    for m in _FROM_IMPORT.finditer(text):
        out.update(f"{m.group(1)}.{n}" for n in re.split(r"[\s,]+", m.group(2)) if f"{m.group(1)}.{n}" in modules)
    for m in _MODULE_NAME.finditer(text):
        name = m.group(1)
        while name and name not in modules:
            name = name.rpartition(".")[0]
        if name:
            out.add(name)
    return out


def unreached_modules(graph: dict[str, set[str]], roots) -> set[str]:
    """The modules of graph ({module: modules it imports}) not reached from roots, where a
    module reaches what it imports, its parent packages, and its package's ``__main__``
    (``python -m`` runs it)."""
    seen, todo = set(), list(roots)
    while todo:
        m = todo.pop()
        if m in seen or m not in graph:
            continue
        seen.add(m)
        parts = m.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]
        todo += [*graph[m], f"{m}.__main__"]
    return set(graph) - seen


def test_the_reach_check_can_fail():
    graph = {"p": {"p.a"}, "p.a": {"p.b"}, "p.b": set(), "p.c": {"p.d"}, "p.d": set(), "p.e": set(),
             "p.e.__main__": set()}
    assert unreached_modules(graph, ["p", "p.e"]) == {"p.c", "p.d"}
    modules = {"p", "p.a", "p.b"}
    assert lazy_imports({"p": ("_LAZY = {'f': 'a', 'g': 'zz'}", True)}, modules) == {"p": {"p.a"}}
    text = "from actiondecomp.gaussians import fit\npython -m actiondecomp.gaussians.warmup --x"
    mods = {PACKAGE, f"{PACKAGE}.gaussians", f"{PACKAGE}.gaussians.fit", f"{PACKAGE}.gaussians.warmup"}
    assert named_modules(text, mods) == {f"{PACKAGE}.gaussians", f"{PACKAGE}.gaussians.fit",
                                         f"{PACKAGE}.gaussians.warmup"}


def test_every_module_is_reached_from_what_users_run():
    modules = library_modules()
    graph = import_graph()
    for package, subs in lazy_imports(_library_sources(), modules).items():
        graph[package] |= subs
    roots = {PACKAGE}
    files = [f for pattern in USER_ENTRY_FILES for f in REPO.glob(pattern)]
    assert any(f.parent.name == "scripts" for f in files), "the check does not see the workflow's scripts"
    for f in files:
        roots |= named_modules(f.read_text(encoding="utf-8"), modules)
    unreached = unreached_modules(graph, roots)
    stale = sorted(set(BENCHMARK_ONLY) - unreached)
    assert not stale, "BENCHMARK_ONLY lists modules users now reach (or that are gone): " + ", ".join(stale)
    bad = sorted(unreached - set(BENCHMARK_ONLY))
    assert not bad, ("modules only tests or benchmarks import (move them to benchmarks/ or remove them): "
                     + ", ".join(bad))


def rule_scripts(text: str) -> dict[str, str]:
    """{rule name: its script: ("" for a rule without one)} of a rule file's text (rules at
    any indent: ingest.smk defines its rules under an ``if``)."""
    heads = list(re.finditer(r"^[ \t]*rule[ \t]+(\w+)[ \t]*:", text, flags=re.M))
    out = {}
    for i, m in enumerate(heads):
        body = text[m.end():heads[i + 1].start() if i + 1 < len(heads) else len(text)]
        script = re.search(r"^[ \t]+script:\s*\n?[ \t]*[\"']([^\"']+)[\"']", body, flags=re.M)
        out[m.group(1)] = script.group(1) if script else ""
    return out


def calls_of(source: str, name: str) -> int:
    """How many calls of a function named ``name`` (bare or as an attribute) ``source`` makes."""
    return sum(isinstance(n, ast.Call) and (getattr(n.func, "id", None) == name or getattr(n.func, "attr", None) == name)
               for n in ast.walk(ast.parse(source)))


def test_the_pass_checks_can_fail():
    text = ("rule a:\n    input:\n        x=1,\n    script:\n        \"../scripts/a.py\"\n\n\n"
            "rule b:\n    script: \"../scripts/b.py\"\n")
    assert rule_scripts(text) == {"a": "../scripts/a.py", "b": "../scripts/b.py"}
    assert calls_of("from m import run_pass\nrun_pass(1)\nm.run_pass(2)\n", "run_pass") == 2


def test_every_decomposition_pass_is_one_script_and_one_library_call():
    scripts = rule_scripts((REPO / "workflow" / "rules" / "decompose.smk").read_text())
    passes = {rule: script for rule, script in scripts.items() if rule != "merge_decomposition"}
    assert passes and set(passes.values()) == {"../scripts/decompose_pass.py"}, passes
    script = (REPO / "workflow" / "scripts" / "decompose_pass.py").read_text()
    assert calls_of(script, "run_pass") == 1


# ---------------------------------------------------------- (j), (k) the workflow's files
WORKFLOW_RULES = [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))]
WORKFLOW_SCRIPTS = sorted((REPO / "workflow" / "scripts").glob("*.py"))


def names_used(source: str, names: set[str]) -> list[tuple[str, int]]:
    """(name, line) of every Python name token of ``names`` in ``source`` (Snakemake's
    rule files tokenize as Python), an attribute (``STUDY.config``) not counted;
    comments and strings are not names."""
    skip = (tokenize.NL, tokenize.NEWLINE, tokenize.COMMENT, tokenize.INDENT, tokenize.DEDENT)
    tokens = [t for t in tokenize.generate_tokens(io.StringIO(source).readline) if t.type not in skip]
    return [(t.string, t.start[0]) for i, t in enumerate(tokens)
            if t.type == tokenize.NAME and t.string in names and (i == 0 or tokens[i - 1].string != ".")
            # a keyword's name (params: config=...) is not a use of the value
            and not (i + 1 < len(tokens) and tokens[i + 1].string == "=")]


def test_the_workflow_checks_can_fail():
    rule = 'rule a:\n    params:\n        x=config["tests"]["seed"],  # config\n        config=STUDY.config,\n'
    assert names_used(rule, {"config"}) == [("config", 3)]
    assert names_used('"""the config"""\nconfigfile: "config.yaml"\n', {"config"}) == []
    assert names_used("t = apply_populations(t, o, c)\n", {"apply_populations"}) == [("apply_populations", 1)]


def test_the_rules_read_the_config_only_through_load_study():
    uses = {path.name: names_used(path.read_text(), {"config"}) for path in WORKFLOW_RULES}
    common = (REPO / "workflow" / "rules" / "common.smk").read_text().splitlines()
    assert [common[line - 2].strip() for _, line in uses.pop("common.smk")] == ["STUDY = load_study("]
    assert not any(uses.values()), uses
    # the loaded config whole is provenance.json's record, not a way around the typed fields
    whole = [line.strip() for path in WORKFLOW_RULES for line in path.read_text().splitlines() if "STUDY.config" in line]
    assert whole == ["config=STUDY.config,"], whole  # the provenance rule's params
    reads = {path.name: names_used(path.read_text(), {"read_manifest", "manifest_files", "manifest_populations"})
             for path in WORKFLOW_RULES}
    assert not any(reads.values()), reads


def test_the_classes_are_given_in_one_place():
    calls = {path.name: names_used(path.read_text(), {"apply_populations"}) for path in WORKFLOW_SCRIPTS}
    assert not any(calls.values()), calls
    given = {path.name: names_used(path.read_text(), {"population_class", "importer_options"})
             for path in WORKFLOW_RULES}
    assert not any(given.values()), given
