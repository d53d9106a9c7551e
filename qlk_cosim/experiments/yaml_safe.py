"""Load a YAML config safely: no aliases, bounded nesting, no duplicate keys, UTF-8 only.

PyYAML's ``safe_load`` expands aliases (a "billion laughs" document takes exponential
time and memory), recurses without bound on deep nesting, and keeps the last of two
equal keys silently. Every problem here is a :class:`YamlError` naming the file, and
the line and column where YAML gives them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError
from yaml.nodes import MappingNode, Node

#: Deepest nesting of lists and mappings a config may have.
MAX_DEPTH = 20


class YamlError(ValueError):
    """A config file that is not acceptable YAML; the message names the file."""


def _where(node_or_mark: Any) -> str:
    mark = getattr(node_or_mark, "start_mark", node_or_mark)
    return f"line {mark.line + 1}, column {mark.column + 1}"


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses aliases, deep nesting and duplicate mapping keys."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise YamlError(
                f"{_where(event)}: aliases (*{event.anchor}) are not allowed; write the value out"
            )
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise YamlError(
                    f"{_where(self.peek_event())}: nested deeper than {MAX_DEPTH} levels"
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key; the base class reports it
                break
            if duplicate:
                raise YamlError(f"{_where(key_node)}: duplicate key {key!r}")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def load_yaml(path: str | Path) -> Any:
    """The document in ``path``; YamlError ``<path>: <where>: <why>`` if it is unacceptable."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise YamlError(f"{p}: cannot read ({exc.strerror or exc})") from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise YamlError(f"{p}: line {line}: not valid UTF-8 (byte {exc.start})") from exc
    loader = _StrictLoader(text)
    try:
        return loader.get_single_data()
    except YamlError as exc:
        raise YamlError(f"{p}: {exc}") from None
    except (yaml.YAMLError, ConstructorError) as exc:
        raise YamlError(f"{p}: cannot parse YAML ({exc})") from exc
    except RecursionError:
        raise YamlError(f"{p}: nested too deeply") from None
    finally:
        loader.dispose()
