"""numba caches a kernel by its own file only; drop_stale_cache must make an edit of a callee count."""
import subprocess
import sys
import textwrap


def _run(folder) -> str:
    code = "import sys; sys.path.insert(0, %r); import guarded; print(guarded.g())" % str(folder)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()


def test_editing_a_callee_recompiles_the_caller(tmp_path):
    (tmp_path / "callee.py").write_text("from numba import njit\n@njit(cache=True)\ndef f():\n    return 1.0\n")
    (tmp_path / "guarded.py").write_text(textwrap.dedent("""
        from numba import njit
        from drill_twin.physics.kernel_cache import drop_stale_cache
        from callee import f
        drop_stale_cache(__file__, ("callee.py",))
        @njit(cache=True)
        def g():
            return f() + 10.0
    """))
    assert _run(tmp_path) == "11.0"
    assert _run(tmp_path) == "11.0"  # second run from the cache
    (tmp_path / "callee.py").write_text("from numba import njit\n@njit(cache=True)\ndef f():\n    return 2.0\n")
    assert _run(tmp_path) == "12.0"
