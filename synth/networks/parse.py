"""Parser for the network grammar.

Grammar (whitespace is ignored between tokens)::

    network := leaf | op "(" network ("," network)+ ")"
    op      := "s" | "p"                  series / parallel
    leaf    := ("k" | "c" | "b") index?   spring / damper / inerter
    index   := [0-9A-Za-z_]+

Element names must be unique within one network, so every element has its own
parameter.  Errors point at the offending character.

Example::

    >>> parse_tree("s(c1,p(c2,k,b))")
    Series(children=(Element(kind=<Kind.DAMPER: 'c'>, name='c1'), Parallel(...)))
"""

from __future__ import annotations

from synth.errors import NetworkParseError
from synth.networks.elements import Kind
from synth.networks.tree import Element, Node, Parallel, Series

#: Deepest nesting of s(...)/p(...) accepted: far beyond any network one can optimise
#: (each level adds an element), well within Python's recursion limit for everything
#: that walks the tree afterwards.
MAX_DEPTH = 100

_INDEX_CHARS = set("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_")


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.pos = 0
        self.names: dict[str, int] = {}
        self.depth = 0

    def error(self, message: str, position: int | None = None) -> NetworkParseError:
        return NetworkParseError(message, self.text, self.pos if position is None else position)

    def skip_space(self) -> None:
        while self.pos < len(self.text) and self.text[self.pos].isspace():
            self.pos += 1

    def peek(self) -> str:
        self.skip_space()
        return self.text[self.pos] if self.pos < len(self.text) else ""

    def expect(self, char: str) -> None:
        got = self.peek()
        if got != char:
            found = repr(got) if got else "end of input"
            raise self.error(f"expected {char!r}, found {found}")
        self.pos += 1

    def parse(self) -> Node:
        if not self.text.strip():
            raise self.error("empty network string", 0)
        node = self.network()
        if self.peek():
            raise self.error(f"unexpected {self.peek()!r} after a complete network")
        return node

    def network(self) -> Node:
        char = self.peek()
        start = self.pos
        if char in ("s", "p"):
            self.pos += 1
            if self.peek() != "(":
                raise self.error(f"'{char}' must be followed by '(' (series/parallel); "
                                 "element names start with k, c or b")
            self.pos += 1
            self.depth += 1
            if self.depth > MAX_DEPTH:
                raise self.error(f"nesting deeper than {MAX_DEPTH} levels of s(...)/p(...); "
                                 "flatten it (s(a,s(b,c)) is s(a,b,c))", start)
            children = [self.network()]
            while self.peek() == ",":
                self.pos += 1
                children.append(self.network())
            self.depth -= 1
            if self.peek() != ")":
                got = self.peek()
                raise self.error(f"expected ',' or ')', found {repr(got) if got else 'end of input'}")
            self.pos += 1
            if len(children) < 2:
                raise self.error(f"'{char}(...)' needs at least two branches", start)
            return (Series if char == "s" else Parallel)(tuple(children))
        if char in ("k", "c", "b"):
            return self.leaf()
        if not char:
            raise self.error("unexpected end of input: expected an element or s(...)/p(...)")
        raise self.error(f"unexpected {char!r}: expected an element (k, c, b) or s(...)/p(...)")

    def leaf(self) -> Element:
        start = self.pos
        kind = Kind(self.text[self.pos])
        self.pos += 1
        while self.pos < len(self.text) and self.text[self.pos] in _INDEX_CHARS:
            self.pos += 1
        name = self.text[start:self.pos]
        if name in self.names:
            raise self.error(f"duplicate element name {name!r} (first at position "
                             f"{self.names[name]}); give each element its own index", start)
        self.names[name] = start
        return Element(kind, name)


def parse_tree(text: str) -> Node:
    """Parse a series-parallel network string into a tree (raises NetworkParseError)."""
    if not isinstance(text, str):
        raise NetworkParseError(f"network must be a string, got {type(text).__name__}")
    return _Parser(text).parse()
