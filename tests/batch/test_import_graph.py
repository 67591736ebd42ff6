"""oss_compare's modules import one another without a cycle (issue 24,
step 2: cli <-> cluster and fitting <-> report were the two), counting the
imports made inside functions too: a cycle there is the same tangle, only
later. Read from the sources (ast), nothing imported."""

import ast
import os

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(os.path.dirname(os.path.dirname(HERE)), "compare", "oss_compare")


def imports(path, modules):
    """The package's modules that the module at path imports, anywhere."""
    found = set()
    for node in ast.walk(ast.parse(open(path).read())):
        if isinstance(node, ast.ImportFrom):
            inside = node.level == 1 or node.module == "oss_compare" or \
                (node.module or "").startswith("oss_compare.")
            if not inside:
                continue
            base = (node.module or "").removeprefix("oss_compare").lstrip(".") if node.level == 0 else \
                (node.module or "")
            if base:
                found.add(base.split(".")[0])
            else:
                found.update(a.name for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name.split(".")[1] for a in node.names if a.name.startswith("oss_compare."))
    return found & modules


def graph():
    modules = {n[:-3] for n in os.listdir(PACKAGE) if n.endswith(".py") and n != "__init__.py"}
    return {m: imports(os.path.join(PACKAGE, m + ".py"), modules) - {m} for m in modules}


def cycle(g):
    """One cycle of the graph as a list of modules, or None."""
    state = {}

    def visit(m, path):
        state[m] = "open"
        for n in sorted(g[m]):
            if state.get(n) == "open":
                return path[path.index(n):] + [n]
            if n not in state:
                found = visit(n, path + [n])
                if found:
                    return found
        state[m] = "done"
        return None
    for m in sorted(g):
        if m not in state:
            found = visit(m, [m])
            if found:
                return found
    return None


def test_the_graph_is_read():
    g = graph()
    assert {"runner", "job"} <= g["cli"] and "runner" in g["cluster"] and "dask_task" in g["cluster"]


def test_no_module_imports_itself_back():
    assert cycle(graph()) is None, " -> ".join(cycle(graph()))


def test_a_cycle_is_found():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
