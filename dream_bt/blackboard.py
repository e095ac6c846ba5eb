"""Blackboard scopes with BehaviorTree.CPP's rules, stored in py_trees' blackboard.

Every tree gets its own root namespace in :class:`py_trees.blackboard.Blackboard`, and every ``<SubTree>``
instance a namespace below its parent's. A key written in a subtree resolves, as in BehaviorTree.CPP v4:

1. ``@key`` is the root blackboard's ``key``;
2. a key the ``<SubTree>`` remaps (``key="{parent_key}"``, or ``key="{=}"``) is the parent's key;
3. with ``_autoremap="true"``, every key not starting with ``_`` is the parent's key of the same name;
4. anything else is the subtree's own.

Resolution is a pure function of the scope chain, so nodes resolve their port keys once, when built.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping
from typing import Any

from py_trees.blackboard import Blackboard

_tree_counter = itertools.count(1)
_UNSAFE = re.compile(r"[^A-Za-z0-9_\-]")


def sanitize(component: str) -> str:
    """A namespace component with py_trees' separators (``/``, ``.``) and odd characters replaced."""
    return _UNSAFE.sub("_", component) or "_"


class Scope:
    """One blackboard: the root of a tree or one ``<SubTree>`` instance.

    Args:
        namespace: the absolute py_trees namespace of this blackboard's own entries.
        parent: the enclosing scope (``None`` for the root).
        remap: this subtree's keys that are the parent's keys (subtree key -> parent key).
        autoremap: BehaviorTree.CPP's ``_autoremap``.
    """

    def __init__(
        self,
        namespace: str,
        parent: Scope | None = None,
        remap: Mapping[str, str] | None = None,
        autoremap: bool = False,
    ) -> None:
        self.namespace = namespace.rstrip("/") or "/"
        self.parent = parent
        self.remap = dict(remap or {})
        self.autoremap = autoremap
        self._children = itertools.count(1)

    @classmethod
    def new_root(cls, label: str = "tree") -> Scope:
        """A fresh root scope in a namespace no other tree in this process uses."""
        return cls(f"/{sanitize(label)}_{next(_tree_counter)}")

    @property
    def root(self) -> Scope:
        """The root scope of this scope's tree."""
        scope = self
        while scope.parent is not None:
            scope = scope.parent
        return scope

    def child(self, label: str, remap: Mapping[str, str], autoremap: bool) -> Scope:
        """A new subtree scope below this one."""
        namespace = f"{self.namespace.rstrip('/')}/{sanitize(label)}_{next(self._children)}"
        return Scope(namespace, self, remap, autoremap)

    def resolve(self, key: str) -> str:
        """The absolute py_trees key that ``key``, written in this scope, stands for."""
        if key.startswith("@"):
            return self.root.own_key(key[1:])
        if self.parent is not None:
            if key in self.remap:
                return self.parent.resolve(self.remap[key])
            if self.autoremap and not key.startswith("_"):
                return self.parent.resolve(key)
        return self.own_key(key)

    def own_key(self, key: str) -> str:
        """The absolute key of an entry that belongs to this scope itself."""
        return f"{self.namespace.rstrip('/')}/{key}"

    def entries(self) -> dict[str, Any]:
        """This scope's own entries (not those of nested subtrees or node-private port storage)."""
        prefix = self.namespace.rstrip("/") + "/"
        out: dict[str, Any] = {}
        for key, value in Blackboard.storage.items():
            if key.startswith(prefix):
                rest = key[len(prefix) :]
                if "/" not in rest:
                    out[rest] = value
        return out

    def clear(self) -> None:
        """Remove every entry of this scope and the scopes below it."""
        prefix = self.namespace.rstrip("/") + "/"
        for key in [k for k in Blackboard.storage if k.startswith(prefix)]:
            del Blackboard.storage[key]


class ScopeEnvironment:
    """A scripting environment (see :mod:`dream_bt.scripting`) over one scope's blackboard."""

    def __init__(self, scope: Scope, enums: Mapping[str, int] | None = None) -> None:
        self.scope = scope
        self.enums: Mapping[str, int] = enums or {}

    def has(self, name: str) -> bool:
        """Whether the entry exists."""
        return self.scope.resolve(name) in Blackboard.storage

    def get(self, name: str) -> Any:
        """The entry's value.

        Raises:
            KeyError: when there is no such entry.
        """
        return Blackboard.storage[self.scope.resolve(name)]

    def set(self, name: str, value: Any) -> None:
        """Create or overwrite the entry."""
        Blackboard.storage[self.scope.resolve(name)] = value
