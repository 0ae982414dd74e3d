"""The documents stay true to the project: no development log in tracked files, every command the
README names answers ``--help``, and every relative link in the README and docs/ resolves."""
import os
import re
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# built so that this file does not match itself
HISTORY = re.compile("sess" + r"ion[ _-]?\d+", re.IGNORECASE)
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
DOCS = ["README.md", "benchmarks/RESULTS.md", "benchmarks/README.md", "experiments/README.md"]


def tracked_files():
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [f for f in out.splitlines() if os.path.isfile(os.path.join(ROOT, f))]


def markdown_files():
    docs = [os.path.join("docs", f) for f in sorted(os.listdir(os.path.join(ROOT, "docs"))) if f.endswith(".md")]
    return DOCS + docs


def test_history_pattern_catches_what_it_must():
    assert HISTORY.search("as in Sess" + "ion 29's run") and HISTORY.search("cpu_2026_sess" + "ion19.json")
    assert not HISTORY.search("one session of the device") and not HISTORY.search("sessions")


def test_no_development_history_in_tracked_files():
    hits = []
    for f in tracked_files():
        if HISTORY.search(f):
            hits.append(f"{f}: file name")
            continue
        with open(os.path.join(ROOT, f), "rb") as fh:
            data = fh.read()
        if b"\0" in data[:4096]:
            continue  # binary
        for i, line in enumerate(data.decode("utf-8", "replace").splitlines(), 1):
            if HISTORY.search(line):
                hits.append(f"{f}:{i}: {line.strip()[:100]}")
    assert not hits, "\n".join(hits[:20])


def test_readme_is_short():
    with open(os.path.join(ROOT, "README.md")) as fh:
        assert len(fh.read().splitlines()) <= 160


@pytest.mark.parametrize("doc", markdown_files())
def test_every_relative_link_resolves(doc):
    with open(os.path.join(ROOT, doc)) as fh:
        text = fh.read()
    base = os.path.dirname(os.path.join(ROOT, doc))
    missing = []
    for target in LINK.findall(text):
        if re.match(r"[a-z]+://|mailto:|#", target):
            continue
        path = target.split("#")[0]
        if path and not os.path.exists(os.path.join(base, path)):
            missing.append(target)
    assert not missing, f"{doc}: {missing}"


def readme_commands():
    with open(os.path.join(ROOT, "README.md")) as fh:
        text = fh.read()
    return sorted(set(re.findall(r"`nsmbs ([a-z][a-z-]*)", text)))


def test_readme_names_the_commands():
    assert {"run", "resume", "report", "scene", "evaluate", "bench"} <= set(readme_commands())


@pytest.mark.parametrize("command", readme_commands())
def test_every_readme_command_answers_help(command, capsys):
    from nsmbs_jax.cli import main
    with pytest.raises(SystemExit) as done:
        main([command, "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert "usage:" in out and len(out.splitlines()) >= 3
