"""The derivation cache: hit, miss, stale and corrupt entries (in a temporary cache dir)."""

import json

import pytest
import sympy as sp

from truss.symbolic import (
    _cache,
    _derive,
    derive,
)


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("VMTRUSS_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture
def counter(monkeypatch):
    calls = {"n": 0}
    real = _derive._derive_reduced

    def counting(*args, **kwargs):
        calls["n"] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(_derive, "_derive_reduced", counting)
    return calls


def _entry(cache_dir):
    files = sorted(cache_dir.glob("*.json"))
    assert len(files) == 1
    return files[0]


def test_miss_then_hit(cache_dir, counter):
    first = derive("reduced")
    assert first.source == "derived" and counter["n"] == 1
    path = _entry(cache_dir)
    assert path.stem == first.key
    second = derive("reduced")
    assert second.source == "cache" and counter["n"] == 1  # no re-derivation
    assert second.key == first.key
    for name, expr in first.expressions.items():
        assert second[name] == expr, name  # exact structural round trip
    # no pickle: plain JSON text with srepr-style expressions
    data = json.loads(path.read_text())
    assert data["key"] == first.key
    assert data["expressions"]["W_A"].startswith("Mul(")


@pytest.mark.parametrize(
    "corrupt",
    [
        lambda p: p.write_text("{not json"),
        lambda p: p.write_text(""),
        lambda p: p.write_bytes(b"\x80\x81\xff"),
        lambda p: p.write_text(json.dumps({**json.loads(p.read_text()), "key": "0" * 64})),
        lambda p: p.write_text(
            json.dumps(
                {**json.loads(p.read_text()), "expressions": {"W_A": "__import__('os').getcwd()"}}
            )
        ),
        lambda p: p.write_text(
            json.dumps({**json.loads(p.read_text()), "expressions": {"W_A": "Mul(Symbol("}})
        ),
    ],
    ids=["bad-json", "empty", "binary", "wrong-key", "code-injection", "bad-srepr"],
)
def test_corrupt_entry_is_rebuilt(cache_dir, counter, corrupt):
    derive("reduced")
    path = _entry(cache_dir)
    corrupt(path)
    again = derive("reduced")
    assert again.source == "derived" and counter["n"] == 2
    # and the rewritten entry is good again
    assert derive("reduced").source == "cache" and counter["n"] == 2
    assert json.loads(path.read_text())["key"] == again.key


def test_key_depends_on_inputs(cache_dir, monkeypatch):
    k_reduced, _ = _cache.cache_key({"model": "reduced", "order": 4, "convention": "code"})
    k_paper, _ = _cache.cache_key({"model": "reduced", "order": 4, "convention": "paper"})
    k_exact, _ = _cache.cache_key({"model": "exact", "order": 4, "convention": "code"})
    assert len({k_reduced, k_paper, k_exact}) == 3
    monkeypatch.setattr(_cache, "source_hash", lambda: "changed source")
    k_changed, _ = _cache.cache_key({"model": "reduced", "order": 4, "convention": "code"})
    assert k_changed != k_reduced  # a change of the derivation code invalidates the entry
    monkeypatch.setattr(_cache.sp, "__version__", "0.0.0")
    assert _cache.cache_key({"model": "reduced", "order": 4, "convention": "code"})[0] != k_changed


def test_stale_entry_is_not_used(cache_dir, counter, monkeypatch):
    derive("reduced")
    monkeypatch.setattr(_cache, "source_hash", lambda: "new source")
    assert derive("reduced").source == "derived" and counter["n"] == 2
    assert len(list(cache_dir.glob("*.json"))) == 2


def test_unwritable_cache_dir_still_derives(tmp_path, monkeypatch, counter):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("VMTRUSS_CACHE_DIR", str(blocker / "sub"))
    assert derive("reduced").source == "derived"
    assert derive("reduced").source == "derived"  # nothing could be stored


def test_no_temporary_files_left(cache_dir):
    derive("reduced")
    assert [p.name for p in cache_dir.iterdir() if not p.name.endswith(".json")] == []


def test_parse_rejects_non_sympy():
    with pytest.raises(ValueError):
        _cache.parse_srepr("open('x')")
    with pytest.raises(ValueError):
        _cache.parse_srepr("Symbol('x').__class__")
    assert _cache.parse_srepr("Symbol('x', real=True)") == sp.Symbol("x", real=True)


def test_bad_arguments():
    with pytest.raises(ValueError, match="model"):
        derive("cubic")
    with pytest.raises(ValueError, match="order"):
        derive("reduced", order=6)
    with pytest.raises(ValueError, match="convention"):
        derive("reduced", convention="other")
