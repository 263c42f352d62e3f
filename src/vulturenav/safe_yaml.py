"""YAML for untrusted files: a safe loader with limits, shared by scenario files and planner config files.

``load(text)`` is ``yaml.safe_load`` plus what a hostile file needs (docs/scenarios.md, "Limits"):

- a key given twice in one mapping is refused (PyYAML would silently keep the last one);
- a key must be hashable (``? [a, b]`` or a mapping or set key is refused, not a TypeError);
- nesting deeper than ``MAX_DEPTH`` is refused while composing (no RecursionError);
- a document may have at most ``MAX_NODES`` nodes, each use of an alias counting as a copy of the
  node it names (so a "billion laughs" file of 500 bytes is refused at once: expanded sizes are
  counted, never expanded); an alias inside the node it names (a recursive structure) is refused;
- a value that the constructor cannot build (an integer of more than 4300 digits, a date such as
  ``2021-13-45``, bad base64) is refused with its line;
- a set (``!!set {a, b}``) is refused with its line: no field is a set, and one given where a list belongs
  would lose its order.

``read_text(path, max_bytes)`` reads such a file: a regular file only (a FIFO, a device or a socket
is refused before anything is read from it, so a named pipe without a writer cannot block the
read), at most ``max_bytes``, UTF-8 (a leading byte order mark dropped); every refusal is a one-line ``UnreadableFile``.

Every refusal of ``load`` is a ``yaml.MarkedYAMLError`` (a ``yaml.YAMLError``) whose ``problem`` is one line and
whose ``problem_mark`` is where it happened, so callers report it as they report a syntax error; each
refusal listed above is a ``LimitError`` (a subclass), so a caller tells it from plain YAML syntax by its
type, never by its text.
The C parser of libyaml is used when PyYAML has it (about 3x faster). A document without anchors,
aliases, merge keys or tags on its lists and mappings (every scenario file we know) is built straight
from the parser's events, with the same limits, the same scalar resolution and constructors, and
each distinct scalar resolved once (``_load_plain``: 10,000 walls load about 5x faster); anything
else, and any refusal, goes through PyYAML's Python composer with the limits above (``_load_full``),
so both give the same data and the same errors.
"""

from __future__ import annotations

import math
import os
import reprlib
import stat
import unicodedata
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.events import (
    AliasEvent,
    DocumentEndEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
)
from yaml.nodes import ScalarNode
from yaml.resolver import BaseResolver, Resolver

MAX_DEPTH = 64  # a scenario file needs 7 levels (obstacles[i].motion.points[j][k])
MAX_NODES = 250_000  # in one document, aliases expanded: 10,000 circle obstacles are 110,000
MAX_INT_DIGITS = 4300  # Python's own limit for int(str) (sys.get_int_max_str_digits())
_MAX_INT_BITS = int(MAX_INT_DIGITS / 0.30103)  # bits of the largest integer of MAX_INT_DIGITS decimal digits

if yaml.__with_libyaml__:
    from yaml._yaml import CParser as _Parser
else:  # pragma: no cover - PyYAML built without libyaml
    from yaml.parser import Parser as _Parser
    from yaml.reader import Reader
    from yaml.scanner import Scanner


_JOINERS = "\u200c\u200d"  # zero-width (non-)joiners: format characters that some scripts and emoji need


def unsafe_to_print(c: str) -> bool:
    """Whether character ``c`` is a control, line-separator or invisible format character (an escape
    sequence, a carriage return, a right-to-left override): text holding one rewrites what a terminal
    or a page shows."""
    return unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp") and c not in _JOINERS


def printable(text: str) -> str:
    """``text`` on one line, each character ``unsafe_to_print`` shown as its escape (``\\x1b``)."""
    text = " ".join(str(text).split())
    return "".join(c.encode("unicode_escape").decode("ascii") if unsafe_to_print(c) else c for c in text)


class UnreadableFile(ValueError):
    """A file that ``read_text`` refuses; ``str()`` is one line (``problem``), without the file's name."""

    def __init__(self, problem: str, kind: str):
        self.problem, self.kind = problem, kind  # kind: missing, folder, special, too_large, not_utf8, os
        super().__init__(problem)


def read_bytes(path: str | os.PathLike, max_bytes: int) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``; a FIFO, device, socket or folder is refused unread."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)  # O_NONBLOCK: opening a FIFO without a writer returns at once
    except FileNotFoundError:
        raise UnreadableFile("file not found", "missing") from None
    except IsADirectoryError:
        raise UnreadableFile("is a folder, not a file", "folder") from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the name
        raise UnreadableFile(f"cannot read the file ({getattr(exc, 'strerror', None) or exc})", "os") from None
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            raise UnreadableFile("is a folder, not a file", "folder")
        if not stat.S_ISREG(mode):
            kind = ("a named pipe (FIFO)" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode)
                    else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a regular file")
            raise UnreadableFile(f"is {kind}, not a regular file: refused without reading it", "special")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as f:
            fd = -1  # closed by the file object from here on
            raw = f.read(max_bytes + 1)  # never more than the limit, whatever the file claims to be
    except OSError as exc:
        raise UnreadableFile(f"cannot read the file ({exc.strerror or exc})", "os") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(raw) > max_bytes:
        raise UnreadableFile(f"the file is larger than the limit of {max_bytes:,} bytes", "too_large")
    return raw


def read_text(path: str | os.PathLike, max_bytes: int) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes`` (``read_bytes``), refusing any other bytes; a
    leading byte order mark is dropped (YAML skips it; ``json.loads`` refused a JSON file that has one)."""
    raw = read_bytes(path, max_bytes)
    try:
        return raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        raise UnreadableFile(f"not UTF-8 text (byte {exc.start})", "not_utf8") from None


class LimitError(yaml.MarkedYAMLError):
    """A document ``load`` refuses beyond YAML's syntax: too deep, too many values, a recursive alias, an
    integer of too many digits, a value that cannot be built, a repeated or unhashable key."""

    def __init__(self, problem: str, mark=None):
        super().__init__(None, None, problem, mark)


class _LimitedComposer(Composer):
    """PyYAML's composer with a depth limit, counted alias expansion and no recursive aliases."""

    def __init__(self):
        super().__init__()
        self._depth = 0
        self._sizes: dict[int, int] = {}  # id(node) -> expanded size, once the node is complete
        self._nodes = 0

    def compose_document(self):
        """One document, with fresh counters."""
        self._depth = self._nodes = 0
        self._sizes = {}
        return super().compose_document()

    def _count(self, size: int, event, how: str) -> None:
        """Add ``size`` nodes to the document's count; refuse the document beyond MAX_NODES."""
        self._nodes += size
        if self._nodes > MAX_NODES:
            raise LimitError(f"more than {MAX_NODES:,} values{how}", event.start_mark)

    def compose_node(self, parent, index):
        """A node; an alias adds the expanded size of the node it names to the document's count."""
        if self.check_event(AliasEvent):
            event = self.peek_event()
            node = self.anchors.get(event.anchor)
            if node is not None:
                size = self._sizes.get(id(node))
                if size is None:
                    raise LimitError(f"alias *{event.anchor} is used inside the node it names (a recursive structure)", event.start_mark)
                self._count(size, event, " (counting aliases expanded)")
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise LimitError(f"nested more than {MAX_DEPTH} levels deep", self.peek_event().start_mark)
        before = self._nodes
        self._count(1, self.peek_event(), "")
        node = super().compose_node(parent, index)
        self._depth -= 1
        self._sizes[id(node)] = self._nodes - before
        return node


class _LimitedConstructor(SafeConstructor):
    """The safe constructor; mappings refuse repeated and unhashable keys; failures carry their line."""

    def construct_object(self, node, deep=False):
        """Build one node; a ValueError, TypeError or OverflowError becomes a marked error."""
        try:
            return super().construct_object(node, deep=deep)
        except yaml.YAMLError:
            raise
        except (ValueError, TypeError, OverflowError) as exc:
            raise LimitError(f"cannot read this {_kind(node)}: {_first_line(exc)}", node.start_mark) from None

    def construct_yaml_int(self, node):
        """An int, refusing more digits than Python converts (before trying)."""
        if len(str(node.value)) > MAX_INT_DIGITS:
            raise LimitError(f"an integer with more than {MAX_INT_DIGITS} digits", node.start_mark)
        value = super().construct_yaml_int(node)
        if abs(value).bit_length() > _MAX_INT_BITS:  # 0x... and 0b... literals are not limited by Python
            raise LimitError(f"an integer with more than {MAX_INT_DIGITS} digits", node.start_mark)
        return value

    def construct_unique_mapping(self, node, deep=False):
        """A mapping whose keys are hashable and given once each (merged ``<<`` keys may be overridden)."""
        if not isinstance(node, yaml.MappingNode):
            raise ConstructorError(None, None, f"expected a mapping, but found {node.id}", node.start_mark)
        seen = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=deep)
            try:
                hash(key)
            except TypeError:
                raise LimitError(f"a key must be a plain value, not a {type(key).__name__}", key_node.start_mark) from None
            if key in seen:
                raise LimitError(f"key {short_repr(key)} is given twice", key_node.start_mark)
            seen.add(key)
        self.flatten_mapping(node)
        return {self.construct_object(k, deep=deep): self.construct_object(v, deep=deep) for k, v in node.value}


def _construct_mapping(constructor: _LimitedConstructor, node) -> Any:
    """The constructor of plain mappings (a generator, so that recursive data stays possible)."""
    data: dict = {}
    yield data
    data.update(constructor.construct_unique_mapping(node))


def _refuse_set(constructor: _LimitedConstructor, node) -> Any:
    """A ``!!set`` is refused: no field of ours is a set, and one read where a list belongs (a point, bounds,
    search_bounds) came out in hash order (``start: !!set {18, 17}`` was (17, 18))."""
    raise LimitError("a set (!!set) is not accepted here: its order is not kept; write a list [a, b]",
                     node.start_mark)


_LimitedConstructor.add_constructor("tag:yaml.org,2002:int", _LimitedConstructor.construct_yaml_int)
_LimitedConstructor.add_constructor("tag:yaml.org,2002:set", _refuse_set)
_LimitedConstructor.add_constructor("tag:yaml.org,2002:map", _construct_mapping)


def _kind(node) -> str:
    """'value', 'list' or 'mapping' for a node."""
    return {"scalar": "value", "sequence": "list"}.get(node.id, node.id)


def _first_line(exc: BaseException) -> str:
    """The first line of an exception's text, at most 120 characters."""
    text = (str(exc).splitlines() or [type(exc).__name__])[0]
    return text if len(text) <= 120 else text[:117] + "..."


class _ShortRepr(reprlib.Repr):
    """reprlib's bounded repr (a few items, levels and characters), also for integers of any size."""

    def __init__(self):
        super().__init__()
        self.maxlevel, self.maxlist, self.maxtuple, self.maxdict, self.maxset = 3, 4, 4, 4, 4
        self.maxstring = self.maxother = 40
        self.maxlong = 40

    def repr_int(self, x, level):
        """A long integer by its number of digits (repr() of one above 4300 digits raises)."""
        if x.bit_length() > 128:
            return f"<an integer of about {x.bit_length() * math.log10(2):.0f} digits>"
        return repr(x)


_REPR = _ShortRepr()


def short_repr(value: Any) -> str:
    """A short repr of a user's value for an error message, at a cost bounded whatever the value's size."""
    text = _REPR.repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


if yaml.__with_libyaml__:

    class SafeLimitedLoader(_LimitedComposer, _Parser, _LimitedConstructor, Resolver):
        """The loader: libyaml's parser, the limited composer and constructor, the standard resolver."""

        def __init__(self, stream):
            _Parser.__init__(self, stream)
            _LimitedComposer.__init__(self)
            _LimitedConstructor.__init__(self)
            Resolver.__init__(self)

else:  # pragma: no cover - PyYAML built without libyaml

    class SafeLimitedLoader(Reader, Scanner, _Parser, _LimitedComposer, _LimitedConstructor, Resolver):
        """The loader: PyYAML's pure-Python parser, the limited composer and constructor, the resolver."""

        def __init__(self, stream):
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            _Parser.__init__(self)
            _LimitedComposer.__init__(self)
            _LimitedConstructor.__init__(self)
            Resolver.__init__(self)


def load(text: str) -> Any:
    """The data of one YAML document, refusing what a hostile file could do (module docstring)."""
    try:
        return _load_plain(text)
    except _NotPlain:
        return _load_full(text)


def _load_full(text: str) -> Any:
    """``load`` through PyYAML's composer and constructor with the limits (any document)."""
    loader = SafeLimitedLoader(text)
    try:
        return loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        if "maximum nesting depth" in str(exc.problem):  # libyaml's own limit (PyYAML >= 6.0.4): same as ours
            raise LimitError(f"nested more than {MAX_DEPTH} levels deep", exc.problem_mark) from None
        raise
    finally:
        loader.dispose()


class _NotPlain(Exception):
    """What ``_load_plain`` leaves to ``_load_full``: an anchor, alias, merge key or tag, or anything refused."""


_SCALAR_TAGS = frozenset("tag:yaml.org,2002:" + t for t in ("null", "bool", "int", "float", "str", "binary", "timestamp"))
_PLAIN_CONTAINER_TAGS = {SequenceStartEvent: (None, "!", BaseResolver.DEFAULT_SEQUENCE_TAG),
                         MappingStartEvent: (None, "!", BaseResolver.DEFAULT_MAPPING_TAG)}
_MISSING = object()


def _load_plain(text: str) -> Any:
    """``load`` of a plain document (no anchors, aliases, merge keys, container tags) from the parser's events.

    Scalars are resolved and built by the loader's own resolver and constructors, once per distinct
    (tag, text, style); the depth, value-count and repeated-key checks are those of the full path.
    Raises _NotPlain for anything else, and for anything the full path refuses (it then says why).
    """
    loader = SafeLimitedLoader(text)
    try:
        return _build_plain(loader)
    except (yaml.YAMLError, ValueError, TypeError, OverflowError):
        raise _NotPlain from None
    finally:
        loader.dispose()


def _build_plain(loader) -> Any:
    """The events of ``loader`` as data (``_load_plain``)."""
    constructors, resolve, get = loader.yaml_constructors, loader.resolve, loader.get_event
    built: dict = {}  # (tag, text, implicit) -> value: scalars are immutable, so equal ones may be shared
    open_: list = []  # the open lists and _OpenMappings, innermost last
    nodes, result = 0, _MISSING
    get()  # StreamStartEvent
    if isinstance(loader.peek_event(), StreamEndEvent):
        return None
    get()  # DocumentStartEvent
    while True:
        event = get()
        kind = type(event)
        if kind is ScalarEvent or kind in _PLAIN_CONTAINER_TAGS:
            nodes += 1
            if event.anchor is not None or len(open_) >= MAX_DEPTH or nodes > MAX_NODES:
                raise _NotPlain
        if kind is ScalarEvent:
            key = (event.tag, event.value, event.implicit)
            value = built.get(key, _MISSING)
            if value is _MISSING:
                tag = event.tag
                if tag is None or tag == "!":
                    tag = resolve(ScalarNode, event.value, event.implicit)
                if tag not in _SCALAR_TAGS:  # a merge key '<<', '=', or a tag for containers on a scalar
                    raise _NotPlain
                node = ScalarNode(tag, event.value, event.start_mark, event.end_mark, event.style)
                value = built[key] = constructors[tag](loader, node)
        elif kind in _PLAIN_CONTAINER_TAGS:
            if event.tag not in _PLAIN_CONTAINER_TAGS[kind]:
                raise _NotPlain
            open_.append([] if kind is SequenceStartEvent else _OpenMapping())
            continue
        elif kind is SequenceEndEvent:
            value = open_.pop()
        elif kind is MappingEndEvent:
            value = open_.pop().data
        elif kind is DocumentEndEvent and result is not _MISSING and isinstance(loader.peek_event(), StreamEndEvent):
            return result
        else:  # an alias, or a second document
            raise _NotPlain
        if not open_:
            result = value
            continue
        top = open_[-1]
        if type(top) is list:
            top.append(value)
        elif top.key is _MISSING:
            if value in top.data:  # a repeated key (or an unhashable one: TypeError)
                raise _NotPlain
            top.key = value
        else:
            top.data[top.key] = value
            top.key = _MISSING


class _OpenMapping:
    """A mapping being built: its data and the key waiting for its value (_MISSING: none)."""

    __slots__ = ("data", "key")

    def __init__(self):
        self.data, self.key = {}, _MISSING
