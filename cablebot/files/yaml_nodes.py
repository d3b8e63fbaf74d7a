"""YAML read as nodes, so that every value keeps its line: the located reader of routing and
robot files (routing_file.py says what they hold).

Scalars are read from their own text: PyYAML's YAML 1.1 rules (``1e-3`` a string, ``017`` octal,
``12:30`` base 60, ``no`` false) never reach the model. A repeated key is an error, not a silent
overwrite. Numbers are ASCII digits (``_`` may group them, as YAML allows).
"""

from __future__ import annotations

import difflib
import math
import re
from pathlib import Path

import yaml

from ..errors import InputError

#: Largest routing or robot file read: a routing file is a few lines; reading stops here, so a
#: path to a huge file or a device (/dev/zero) fails at once.
MAX_FILE_BYTES = 2**20
#: Deepest nesting of lists and mappings read (a routing file needs a few levels).
MAX_DEPTH = 32
_SPECIAL_FLOATS = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}
#: YAML's number forms in ASCII digits (``_`` groups digits, as YAML 1.1 allows); float() would
#: also read full-width and other Unicode digits.
_NUMBER = re.compile(r"^[-+]?(\d[\d_]*\.?[\d_]*|\.\d[\d_]*)([eE][-+]?\d+)?$", re.ASCII)


class Reader:
    """Turns YAML nodes of one file into checked Python values, raising located errors."""

    def __init__(self, path: Path, shown: str, aliases: dict[str, str] | None = None) -> None:
        self.path = path
        self.shown = shown
        self.aliases = aliases or {}  # names people reach for -> the key they mean, for hints

    def error(self, node: yaml.Node | None, field: str | None, message: str) -> InputError:
        """An InputError at a node of this file.

        Parameters
        ----------
        node : yaml.Node or None
            Where (its line); None: the file as a whole.
        field : str or None
            The dotted field.
        message : str

        Returns
        -------
        InputError
        """
        line = node.start_mark.line + 1 if node is not None else None
        return InputError(message, source=self.shown, line=line, field=field)

    def compose(self, expected: str = "robot: and routing:") -> yaml.Node:
        """The file's YAML node tree (duplicate keys refused later, by ``mapping``).

        Parameters
        ----------
        expected : str, optional
            What the file holds, for the message when it is empty.

        Returns
        -------
        yaml.Node

        Raises
        ------
        InputError
            A missing, unreadable, too large, non-UTF-8 or empty file, or a YAML syntax error.
        """
        try:
            with open(self.path, "rb") as f:
                data = f.read(MAX_FILE_BYTES + 1)
            if len(data) > MAX_FILE_BYTES:
                raise InputError(
                    f"is larger than {MAX_FILE_BYTES // 2**20} MiB: not a routing file (a routing file "
                    "is a short YAML text)",
                    source=self.shown,
                )
            text = data.decode("utf-8")
        except FileNotFoundError:
            raise InputError("no such file", source=self.shown) from None
        except IsADirectoryError:
            raise InputError("is a folder, not a routing file", source=self.shown) from None
        except UnicodeDecodeError as e:
            raise InputError(
                f"byte 0x{e.object[e.start]:02x} is not UTF-8 text (a routing file is UTF-8)",
                source=self.shown,
                line=e.object.count(b"\n", 0, e.start) + 1,
            ) from None
        except OSError as e:
            raise InputError(f"cannot be read ({e})", source=self.shown) from e
        try:
            node = _Replay(self._events(text)).get_single_node()  # (what yaml.compose does, on these events)
        except yaml.reader.ReaderError as e:  # a character YAML text cannot hold (NUL, a control code)
            code = e.character if isinstance(e.character, int) else ord(e.character)
            raise InputError(
                f"character #x{code:04x} is not allowed in YAML text (a control code: remove it)",
                source=self.shown,
                line=text.count("\n", 0, e.position) + 1,
                field=_field_at(text, e.position),
            ) from None
        except yaml.MarkedYAMLError as e:
            mark = e.problem_mark or e.context_mark
            line = mark.line + 1 if mark is not None else None
            raise InputError(f"not valid YAML: {e.problem or e}", source=self.shown, line=line) from e
        except yaml.YAMLError as e:
            raise InputError(f"not valid YAML: {e}", source=self.shown) from e
        if node is None:
            raise InputError(f"the file is empty (expected {expected})", source=self.shown, line=1)
        return node

    def _events(self, text: str) -> list[yaml.Event]:
        """The text's YAML events, lists and mappings nested deeper than MAX_DEPTH refused before
        composing (PyYAML's composer recurses once a level: 500 levels, a 1 KB file, would be a
        RecursionError)."""
        events = []
        depth = 0
        key: str | None = None
        expect_key = False  # at the top mapping's level: the next node is a key
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            events.append(event)
            if depth == 1 and isinstance(event, (yaml.ScalarEvent, yaml.CollectionStartEvent, yaml.AliasEvent)):
                if expect_key and isinstance(event, yaml.ScalarEvent):
                    key = event.value
                expect_key = not expect_key
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth == 1:
                    expect_key = isinstance(event, yaml.MappingStartEvent)
                if depth > MAX_DEPTH:
                    mark = event.start_mark
                    raise InputError(
                        f"nested deeper than {MAX_DEPTH} levels: not a routing file",
                        source=self.shown,
                        line=mark.line + 1 if mark is not None else None,
                        field=key,
                    )
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
        return events

    def mapping(self, node: yaml.Node, field: str, allowed: tuple[str, ...]) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """The keys of a mapping node with their key and value nodes; unknown or repeated keys fail.

        Parameters
        ----------
        node : yaml.Node
        field : str
            The mapping's dotted field ('' at the top).
        allowed : tuple of str
            The keys it may have.

        Returns
        -------
        dict of str to (yaml.Node, yaml.Node)
            Each key's key node and value node.
        """
        if not isinstance(node, yaml.MappingNode):
            kind = "a list" if isinstance(node, yaml.SequenceNode) else quote_scalar(node.value)
            raise self.error(node, field or None, f"expected a mapping of keys ({', '.join(allowed)}), got {kind}")
        out: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node.value)
            where = f"{field}.{key}" if field else key
            if key in out:
                first = out[key][0].start_mark.line + 1
                raise self.error(key_node, where, f"repeated key (first given on line {first})")
            if key not in allowed:
                aliases = {k: v for k, v in self.aliases.items() if v in allowed}
                close = difflib.get_close_matches(key, [*allowed, *aliases], n=1)
                if close:
                    hint = f"; did you mean {aliases.get(close[0], close[0])!r}?"
                else:
                    hint = f" (known keys: {', '.join(allowed)})"
                raise self.error(key_node, where, f"unknown key {key!r}{hint}")
            out[key] = (key_node, value_node)
        return out

    def number(self, node: yaml.Node, field: str) -> float:
        """A finite number from a plain scalar's own text.

        Parameters
        ----------
        node : yaml.Node
        field : str

        Returns
        -------
        float
        """
        if not isinstance(node, yaml.ScalarNode):
            raise self.error(node, field, "expected a number, got a list or mapping")
        text = node.value.strip()
        if node.style is None and text.lower() in _SPECIAL_FLOATS:
            value = _SPECIAL_FLOATS[text.lower()]
        elif node.style is None and _NUMBER.match(text):
            value = float(text.replace("_", ""))
        else:
            raise self.error(node, field, f"{text!r} is not a number")
        if not math.isfinite(value):
            raise self.error(node, field, f"{text} is not a finite number")
        return value

    def text(self, node: yaml.Node, field: str) -> str:
        """A scalar's text.

        Parameters
        ----------
        node : yaml.Node
        field : str

        Returns
        -------
        str
        """
        if not isinstance(node, yaml.ScalarNode):
            raise self.error(node, field, "expected text")
        return node.value

    def numbers(self, node: yaml.Node, field: str) -> tuple[list[float], list[yaml.Node]]:
        """One number or a list of numbers, with the node of each.

        Parameters
        ----------
        node : yaml.Node
        field : str

        Returns
        -------
        numbers : list of float
        nodes : list of yaml.Node
        """
        if isinstance(node, yaml.SequenceNode):
            if not node.value:
                raise self.error(node, field, "the list is empty (one angle per segment, or one for all)")
            return [self.number(item, f"{field}[{i}]") for i, item in enumerate(node.value)], list(node.value)
        return [self.number(node, field)], [node]


class _Replay(yaml.SafeLoader):
    """PyYAML's SafeLoader composing nodes from events already parsed: the depth check parses
    the text, and composing its events gives the nodes (and the errors) ``yaml.compose`` would,
    without parsing the text a second time (about 0.7 ms of a solve's start-up)."""

    def __init__(self, events: list[yaml.Event]) -> None:  # no Reader, Scanner nor Parser: no text
        yaml.composer.Composer.__init__(self)
        yaml.resolver.Resolver.__init__(self)
        upcoming = iter(events)
        self.current_event = None
        self.state = lambda: next(upcoming, None)  # the Parser's next event, as its check/peek/get_event take it


def _field_at(text: str, index: int) -> str | None:
    """The field (``routing.phi``) whose key or value holds character ``index`` of ``text``, read
    from the text with the characters YAML refuses made spaces; None when it cannot be told."""
    clean = yaml.reader.Reader.NON_PRINTABLE.sub(" ", text)
    try:
        node = yaml.compose(clean, Loader=yaml.SafeLoader)
    except (yaml.YAMLError, RecursionError):
        return None
    field = ""
    while isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
        if isinstance(node, yaml.MappingNode):  # the last key at or before the index
            pairs = [(k, v) for k, v in node.value if k.start_mark.index <= index]
            if not pairs:
                break
            key, node = pairs[-1]
            field = f"{field}.{key.value}" if field else str(key.value)
        else:
            items = [(i, v) for i, v in enumerate(node.value) if v.start_mark.index <= index]
            if not items:
                break
            i, node = items[-1]
            field = f"{field}[{i}]"
    return field or None


#: A field's last part: an index (``[1]``) or a key (``.tip_force_N``).
_LAST_PART = re.compile(r"(\[\d+\]|\.[^.\[]*)$")


def _node_of(field_nodes: dict[str, yaml.Node], field: str | None) -> yaml.Node | None:
    """The node of ``field``, else of the nearest field holding it (``loads.tip_force_N`` for
    ``loads.tip_force_N[1]``)."""
    while field:
        if field in field_nodes:
            return field_nodes[field]
        shorter = _LAST_PART.sub("", field)
        field = shorter if shorter != field else ""
    return None


def build_located(reader: Reader, field_nodes: dict[str, yaml.Node], make, rename=None):
    """Call ``make()``; an InputError it raises gets this file and the line of its field, or of
    the nearest field holding it.

    Parameters
    ----------
    reader : Reader
        The file.
    field_nodes : dict of str to yaml.Node
        The node of each field the error may name.
    make : callable
        Builds the value (a model class, a check).
    rename : callable, optional
        Maps the field the model names to the one in this file.

    Returns
    -------
    object
        What ``make()`` returns.

    Raises
    ------
    InputError
        ``make``'s, located in this file.
    """
    try:
        return make()
    except InputError as e:
        field = rename(e.field) if rename else e.field
        node = _node_of(field_nodes, field)
        line = node.start_mark.line + 1 if node is not None else None
        raise InputError(e.message, source=reader.shown, line=line, field=field) from None


def yaml_text(value: str) -> str:
    """A text scalar that every YAML reader reads back as this text: a plain word as it is, anything
    else JSON-quoted (a JSON string is a YAML double-quoted scalar).

    A word that YAML 1.1's rules resolve to something other than text (``yes``, ``off``,
    ``null``, ``1e3``, ``0x1F``, ``.inf``, and ``y``, ``n``, which the YAML 1.1 spec's booleans
    hold though PyYAML's do not) is quoted too: this package reads it back as text, but PyYAML's
    ``safe_load`` and other YAML 1.1 readers of the same file would not. A character outside
    printable ASCII is escaped, one past U+FFFF as one ``\\U`` escape: JSON's surrogate pair
    would read back as two lone surrogates (YAML escapes are code points, not UTF-16).

    Parameters
    ----------
    value : str

    Returns
    -------
    str
    """
    import json

    plain = re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.-]*", value) is not None and value not in _SPEC_BOOLEANS
    if plain and _RESOLVER.resolve(yaml.ScalarNode, value, (True, False)) == "tag:yaml.org,2002:str":
        return value
    quoted = json.dumps(value, ensure_ascii=False)  # quotes, backslashes, control characters escaped
    return "".join(c if " " <= c <= "~" else _escape(c) for c in quoted)


#: The YAML 1.1 spec's one-letter booleans, which PyYAML's resolver reads as text.
_SPEC_BOOLEANS = {"y", "Y", "n", "N"}


def _escape(c: str) -> str:
    """A YAML double-quoted escape of one character (its code point, whatever its size)."""
    point = ord(c)
    return f"\\u{point:04x}" if point <= 0xFFFF else f"\\U{point:08x}"


#: PyYAML's resolver of plain scalars to YAML 1.1 types (booleans, null, numbers, dates).
_RESOLVER = yaml.resolver.Resolver()


def quote_scalar(text, limit: int = 60) -> str:
    """A scalar's text for a message, cut to ``limit`` characters (a file can hold megabytes).

    Parameters
    ----------
    text : object
    limit : int, optional

    Returns
    -------
    str
        Quoted.
    """
    text = str(text)
    return repr(text) if len(text) <= limit else repr(text[:limit]) + f" ... ({len(text):,} characters)"
