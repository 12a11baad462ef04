"""The bad-input and fault corpus: every row of every ``cases_*.py`` beside this file (README.md).

Each row runs ``feedsim ARGV`` (in-process through :func:`feedsim.cli.main`, or in a child
process for memory caps, signals and environment) and asserts the contract: the exit status;
on failure exactly one stderr line, no traceback, nothing on stdout; on success nothing on
stderr; no temporary file left anywhere in the case's folder; and the row's own disk state.
"""

from __future__ import annotations

import importlib.util
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from corpus_case import DIR, Case, as_case  # noqa: E402

TEMP_PATTERNS = (".*.tmp", "*.tmp", ".*.probe")  # what feedsim.outputs and the caches leave while writing


def _load_families() -> list[tuple[str, object]]:
    families = []
    for path in sorted(HERE.glob("cases_*.py")):
        name = path.stem
        spec = importlib.util.spec_from_file_location(f"corpus_{name}", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
        families.append((name.removeprefix("cases_"), module))
    return families


def _params() -> list:
    params, seen = [], set()
    for family, module in _load_families():
        for row in module.CASES:
            case = as_case(row)
            pid = f"{family}:{case.id}"
            if pid in seen:
                raise ValueError(f"duplicate corpus case id {pid}")
            seen.add(pid)
            marks = []
            if case.slow:
                marks.append(pytest.mark.slow)
            if case.xfail:
                marks.append(pytest.mark.xfail(strict=True, reason=case.xfail))
            params.append(pytest.param(module, case, id=pid, marks=marks))
    return params


def _subst(text: str, tmp: Path) -> str:
    return text.replace("{tmp}", str(tmp))


def _make_files(case: Case, tmp: Path) -> None:
    for rel, spec in case.files.items():
        path = tmp / _subst(rel, tmp)
        path.parent.mkdir(parents=True, exist_ok=True)
        if spec is DIR:
            path.mkdir(exist_ok=True)
        elif isinstance(spec, bytes):
            path.write_bytes(spec)
        elif isinstance(spec, str):
            path.write_text(spec, encoding="utf-8")
        else:
            spec(path)


def _run_in_process(case: Case, argv: list[str], tmp: Path, capfd, monkeypatch) -> tuple[int, str, str]:
    from feedsim.cli import main

    monkeypatch.chdir(tmp)
    for k, v in case.env.items():
        monkeypatch.setenv(k, _subst(v, tmp))
    if case.cache:
        import feedsim.parts3d.decompose as decompose
        import feedsim.paths as paths

        monkeypatch.setattr(paths, "CACHE_DIR", tmp / "cache")
        monkeypatch.setattr(decompose, "CACHE_DIR", tmp / "cache")
    capfd.readouterr()
    rc = main(argv)
    out = capfd.readouterr()
    return rc, out.out, out.err


def _run_child(case: Case, argv: list[str], tmp: Path) -> tuple[int, str, str]:
    env = dict(os.environ)
    env.update({k: _subst(v, tmp) for k, v in case.env.items()})
    env.setdefault("MUJOCO_GL", "egl")
    limit = None if case.memory_mb is None else case.memory_mb * 1024 * 1024

    def cap() -> None:
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    proc = subprocess.Popen(
        [sys.executable, "-m", "feedsim", *argv],
        cwd=tmp,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=cap,
    )
    try:
        if case.signal is not None:
            signum, pattern = case.signal
            deadline = time.monotonic() + case.timeout_s
            while not list(tmp.glob(pattern)):
                if proc.poll() is not None:
                    out, err = proc.communicate()
                    pytest.fail(f"exited ({proc.returncode}) before {pattern} appeared; stderr: {err!r}")
                if time.monotonic() > deadline:
                    pytest.fail(f"{pattern} did not appear within {case.timeout_s} s")
                time.sleep(0.05)
            proc.send_signal(signum)
        out, err = proc.communicate(timeout=case.timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"did not finish within {case.timeout_s} s")
    return proc.returncode, out, err


@pytest.mark.parametrize(("module", "case"), _params())
def test_corpus(module, case: Case, tmp_path: Path, capfd, monkeypatch) -> None:
    tmp = tmp_path
    make_files = getattr(module, "make_files", None)
    if make_files is not None:
        make_files(tmp)
    _make_files(case, tmp)
    before = {rel: (tmp / rel).read_bytes() for rel in case.unchanged}
    argv = [_subst(a, tmp) for a in case.argv]

    if case.subprocess:
        rc, out, err = _run_child(case, argv, tmp)
    else:
        rc, out, err = _run_in_process(case, argv, tmp, capfd, monkeypatch)

    assert "Traceback" not in err, err
    assert rc == case.exit, f"exit {rc}, expected {case.exit}; stderr: {err!r}"
    if rc != 0:
        lines = err.rstrip("\n").split("\n")
        assert len(lines) == 1 and lines[0].startswith("error: "), f"stderr is not one error line: {err!r}"
        if case.stdout is None:
            assert out == "", f"stdout not empty on failure: {out[:300]!r}"
    else:
        assert err == "", f"stderr not empty on success: {err!r}"
    if case.stderr is not None:
        assert case.stderr in err, f"{case.stderr!r} not in {err!r}"
    if case.stdout is not None:
        assert case.stdout in out, f"{case.stdout!r} not in stdout {out[:300]!r}"
    left = sorted(str(p.relative_to(tmp)) for pat in TEMP_PATTERNS for p in tmp.rglob(pat))
    assert not left, f"temporary files left: {left}"
    for rel, data in before.items():
        assert (tmp / rel).read_bytes() == data, f"{rel} changed"
    for rel in case.absent:
        assert not (tmp / rel).exists(), f"{rel} exists"
    for rel in case.present:
        assert (tmp / rel).exists(), f"{rel} missing"
    if case.check is not None:
        case.check(tmp)
