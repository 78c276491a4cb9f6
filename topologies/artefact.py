"""The shipped admittance families of ≤ 6 elements (a computed, versioned artefact).

``topologies/data/families_sp6.json.gz`` holds the certified grouping of the 2,753
irreducible series-parallel networks of ≤ 6 elements, keyed by :func:`grouping_version`
(a hash of every ``topologies/*.py`` except this loader).  :func:`stored_families` serves
the requests it covers (default filters, ≤ 6 elements) and returns None otherwise.
Layout, why the restriction to ≤ n elements is exact, and the known gap:
``docs/design_notes.md``, "The families artefact".  Regenerate after changing anything
the version covers (minutes of CPU)::

    python -m synth.cli._artefact --write
"""

from __future__ import annotations

import ast
import gzip
import hashlib
import json
import time
from functools import lru_cache
from pathlib import Path

from synth.errors import SynthError
from synth.networks.network import Network
from topologies.enumeration import _Replay, iter_networks
from topologies.families import Family, iter_families_of
from topologies.filters import Filters

#: Where the artefact lives (package data, see pyproject.toml).
ARTEFACT_PATH = Path(__file__).resolve().parent / "data" / "families_sp6.json.gz"
#: Largest element count the artefact covers.
ARTEFACT_MAX_ELEMENTS = 6
#: Layout of the JSON document (bump when the fields change).
FORMAT = 1


class ArtefactError(SynthError):
    """The families artefact is unreadable or inconsistent with the enumeration."""


def grouping_version() -> str:
    """Hash of the enumerator's and the grouping's code (hex, 16 digits).

    The code is every top-level function, class and constant of ``topologies/*.py``
    except this loader, compared as code: docstrings, comments, imports and
    ``__main__`` blocks are left out and the order of the units does not matter, so
    editing documentation or moving code between modules keeps the artefact, while any
    change to the enumerator, the grouping or their constants replaces it.  (The text
    is :func:`ast.unparse`'s; a Python whose output differs sees the artefact as stale
    and recomputes the families, never reads wrong ones.)
    """
    here = Path(__file__).resolve()
    units = []
    for path in sorted(here.parent.glob("*.py")):
        if path.name != here.name:
            units.extend(_code_units(path.read_text(encoding="utf-8")))
    digest = hashlib.sha256()
    for unit in sorted(units):
        digest.update(unit.encode() + b"\0")
    return digest.hexdigest()[:16]


def _code_units(source: str) -> list[str]:
    """The top-level statements of a module that are code, as text without docstrings."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    units = []
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.If) and "__name__" in ast.unparse(node.test):
            continue
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            continue
        units.append(ast.unparse(node))
    return units


def covers(filters: Filters) -> bool:
    """Whether the artefact answers a request with these filters (default filters,
    ≤ :data:`ARTEFACT_MAX_ELEMENTS` elements)."""
    return (filters.max_elements <= ARTEFACT_MAX_ELEMENTS
            and filters == Filters.make(filters.max_elements))


@lru_cache(maxsize=1)
def _document(path: Path, version: str) -> dict | None:
    """The artefact's JSON if it exists and has this version and format, else None."""
    if not path.exists():
        return None
    try:
        with gzip.open(path, "rt", encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as exc:
        raise ArtefactError(f"cannot read the families artefact {path}: {exc}") from None
    if doc.get("format") != FORMAT or doc.get("version") != version:
        return None
    return doc


def stored_families(filters: Filters, networks=None, path: Path = ARTEFACT_PATH) -> list[Family] | None:
    """The families of a covered request from the artefact, or None (compute them).

    ``networks`` is the request's enumeration (re-iterable; default
    :func:`topologies.iter_networks` with ``filters``); it must match the artefact's
    networks text by text, else :class:`ArtefactError` names the first difference
    (a changed enumeration with an unchanged version cannot happen unless the
    artefact was written by other sources).
    """
    if not covers(filters):
        return None
    doc = _document(path, grouping_version())
    if doc is None or doc["max_elements"] < filters.max_elements:
        return None
    if networks is None:
        networks = iter_networks(filters.max_elements)
    return _families(doc, list(networks), filters.max_elements)


def _families(doc: dict, networks: list[Network], n: int) -> list[Family]:
    """The artefact's ≤ 6 families restricted to ≤ n elements, in streaming order."""
    texts = [entry[0] for entry in doc["networks"]]
    if n == doc["max_elements"]:
        if len(texts) != len(networks):
            raise ArtefactError(f"the artefact lists {len(texts)} networks of ≤ {n} elements, "
                                f"the enumerator {len(networks)}")
    for i, net in enumerate(networks):
        if i >= len(texts) or str(net) != texts[i]:
            raise ArtefactError(f"network {i} of the enumeration is {net}, the artefact's is "
                                f"{texts[i] if i < len(texts) else 'missing'}")
    index = {t: i for i, t in enumerate(texts[:len(networks)])}
    sigs = [tuple(_tuple(s) for s in sig) for sig in doc["signatures"]]
    kept = []
    for fam in doc["families"]:
        members = [index[t] for t in fam["members"] if t in index]
        if members:
            kept.append((fam, members))
    return [Family(networks[members[0]], [networks[i] for i in members], fam["key"],
                   fam["mcmillan_degree"], sigs[fam["signature"]])
            for fam, members in _streaming_order(kept, doc["networks"], len(networks))]


def _tuple(value):
    return tuple(_tuple(v) for v in value) if isinstance(value, list) else value


def _streaming_order(kept: list, entries: list, count: int) -> list:
    """``kept`` (family, member indices) sorted as iter_families_of yields them for the
    first ``count`` networks.

    A network alone in its signature, or without an inverse, is yielded when it is
    read; the other families of a signature when its last network has been read, in
    founding order.  Within one position the immediate family comes first.
    """
    last: dict[int, int] = {}
    members_of: dict[int, int] = {}
    for i, (_, sig, _) in enumerate(entries[:count]):
        last[sig] = i
        members_of[sig] = members_of.get(sig, 0) + 1

    def position(item):
        fam, members = item
        first = members[0]
        _, sig, mergeable = entries[first]
        if members_of[sig] == 1 or not mergeable:
            return (first, 0, first)
        return (last[sig], 1, first)

    return sorted(kept, key=position)


def build_document(max_elements: int = ARTEFACT_MAX_ELEMENTS) -> dict:
    """Compute the ≤ ``max_elements`` families afresh and lay them out as the artefact."""
    record: list = []
    cpu0 = time.process_time()
    families = list(iter_families_of(_Replay(max_elements, {}), record))
    cpu = time.process_time() - cpu0
    networks = list(iter_networks(max_elements))
    sig_ids: dict[tuple, int] = {}
    for sig, _ in record:
        sig_ids.setdefault(sig, len(sig_ids))
    return {
        "format": FORMAT, "version": grouping_version(), "max_elements": max_elements,
        "filters": "default (irreducible, series-parallel only, kinds kcb, no per-kind "
                   "or reactive limit, min_elements 1)",
        "cpu_s": round(cpu, 1),
        "signatures": list(sig_ids),
        "networks": [[str(net), sig_ids[sig], mergeable]
                     for net, (sig, mergeable) in zip(networks, record)],
        "families": [{"key": f.key, "representative": str(f.representative),
                      "members": [str(m) for m in f.members],
                      "mcmillan_degree": f.mcmillan_degree, "element_count": f.element_count,
                      "signature": sig_ids[f.signature]} for f in families],
    }


def write(path: Path = ARTEFACT_PATH, max_elements: int = ARTEFACT_MAX_ELEMENTS) -> dict:
    """Compute and write the artefact (deterministic bytes: no timestamp in the gzip
    header); returns a summary (families by element count, CPU seconds)."""
    doc = build_document(max_elements)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(doc, separators=(",", ":"))
    with open(path, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0,
                                                filename="") as fh:
        fh.write(text.encode("utf-8"))
    _document.cache_clear()
    by_size: dict[int, int] = {}
    for fam in doc["families"]:
        by_size[fam["element_count"]] = by_size.get(fam["element_count"], 0) + 1
    return {"path": str(path), "bytes": path.stat().st_size, "cpu_s": doc["cpu_s"],
            "families": len(doc["families"]), "networks": len(doc["networks"]),
            "families_by_element_count": dict(sorted(by_size.items()))}
