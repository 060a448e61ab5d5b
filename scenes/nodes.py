"""Scene nodes as the browser has them: created when first shown, changed only where they differ.

Every assignment to a viser handle property goes through viser's runtime type casting and
queues a message, and an update that re-sends what the browser already shows costs server
time and bytes for nothing. A :class:`Node` keeps the values it last sent (plain tuples and
bytes, cheap to compare), so an update first says what the node should show
(:meth:`Node.show`, :meth:`Node.set`, :meth:`Node.hide`, in any order and as often as it
likes) and :meth:`Node.commit` then sends only the differences. A node that is never shown is
never created: nothing is sent for it when a tab connects and nothing is held for it.

Drawing bookkeeping only: no kinematics, no results.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

Vec3 = tuple[float, float, float]


def vec3(p: Any) -> Vec3:
    """A point as a tuple of three Python floats (what nodes store and compare)."""
    return float(p[0]), float(p[1]), float(p[2])


def _key(value: Any) -> Any:
    """A cheap, exact stand-in for ``value`` to compare with what was sent."""
    if isinstance(value, np.ndarray):
        return value.shape, value.dtype.str, value.tobytes()
    return value


class Maker:
    """``add(name, **style, **props)``: how a node is created, its name and fixed style bound
    as :func:`functools.partial` binds them, but with the ``style`` dict shared by every node
    of that style (a partial holds a dict of its own; a tab has dozens of labels)."""

    __slots__ = ("add", "name", "style")

    def __init__(self, add: Callable[..., Any], name: str, style: dict[str, Any]) -> None:
        self.add = add
        self.name = name
        self.style = style
        """Not copied: not to be changed after it is given."""

    def __call__(self, **props: Any) -> Any:
        return self.add(self.name, **self.style, **props)


class Node:
    """One scene node, sent lazily and by difference.

    ``create(**props)`` makes the viser node: a ``scene.add_*`` call with the name and the
    fixed style already bound (this module itself knows nothing of viser). It is called on
    the first :meth:`commit` that shows the node, with every property set so far (``text``,
    ``position``, ``points``, ``colors``, …, named as the handle's properties). ``scale`` is
    a label's font scale (for the label layout).
    """

    __slots__ = ("_create", "_assign", "_handle", "_want", "_dirty", "_sent", "_show",
                 "_sent_show", "scale")

    def __init__(self, create: Callable[..., Any], *, scale: float = 1.0,
                 assign: Callable[[Any, str, Any], None] = setattr) -> None:
        self._create = create
        self._assign = assign
        """How a changed property is set on the handle (``setattr``, or a faster equivalent
        such as :func:`scenes.fastprops.assign`: values here are already exact-compared)."""
        self._handle: Any = None
        self._want: dict[str, Any] = {}
        self._dirty: dict[str, Any] = {}
        """Properties set since the last commit (only those are compared): the keys of a dict,
        which empties back to 64 bytes where a set keeps 216 (a tab has dozens of nodes)."""
        self._sent: dict[str, Any] = {}
        self._show = False
        self._sent_show = False
        self.scale = scale

    # ---- what it should show (nothing is sent here) ----------------------------------------

    def show(self, **props: Any) -> None:
        """Show the node, with these properties changed."""
        self._want.update(props)
        self._dirty.update(props)
        self._show = True

    def set(self, **props: Any) -> None:
        """Change properties, shown or not (a hidden node gets them when shown again)."""
        self._want.update(props)
        self._dirty.update(props)

    def hide(self) -> None:
        self._show = False

    @property
    def shown(self) -> bool:
        return self._show

    def get(self, name: str, default: Any = None) -> Any:
        """A property as it will be after the next commit."""
        return self._want.get(name, default)

    @property
    def visible(self) -> bool:
        """Shown (read-only: use :meth:`show` / :meth:`hide`)."""
        return self._show

    @property
    def text(self) -> str:
        return str(self._want.get("text", ""))

    @property
    def position(self) -> Vec3 | None:
        return self._want.get("position")

    @property
    def anchor(self) -> str | None:
        return self._want.get("anchor")

    def drawn(self, name: str) -> Any:
        """A property as the browser has it (last sent; None if never sent). Exact for the
        tuples, floats and strings nodes hold (their keys are the values themselves)."""
        return self._sent.get(name) if self._sent_show else None

    @property
    def name(self) -> str | None:
        """The scene name the node is (or will be) created with, when it is made by a
        :class:`Maker` (as labels are); None otherwise."""
        return self._create.name if isinstance(self._create, Maker) else None

    @property
    def handle(self) -> Any:
        """The viser handle (None until the node was first shown)."""
        return self._handle

    # ---- sending ---------------------------------------------------------------------------

    def commit(self) -> int:
        """Send what differs from what the browser has; returns the number of changes."""
        if not self._show:
            if self._handle is not None and self._sent_show:
                self._handle.visible = False
                self._sent_show = False
                return 1
            return 0
        if self._handle is None:
            self._handle = self._create(**self._want)
            self._sent = {k: _key(v) for k, v in self._want.items()}
            self._dirty.clear()
            self._sent_show = True
            return 1
        changes = 0
        for name in self._dirty:
            value = self._want[name]
            key = _key(value)
            if self._sent.get(name) != key:
                self._assign(self._handle, name, value)
                self._sent[name] = key
                changes += 1
        self._dirty.clear()
        if not self._sent_show:
            self._handle.visible = True
            self._sent_show = True
            changes += 1
        return changes

    def remove(self) -> None:
        """Remove the node from the browser (if it was ever created)."""
        handle, self._handle = self._handle, None
        self._sent = {}
        self._dirty = dict.fromkeys(self._want)
        self._sent_show = self._show = False
        if handle is not None:
            try:
                handle.remove()
            except Exception:  # noqa: BLE001 - already gone (e.g. the client left)
                pass


class ArrowBatch:
    """Many arrows of one style in one viser ``add_arrows`` node: one message per update for
    all of them (their ends and, when they change, their colours)."""

    def __init__(self, create: Callable[..., Any],
                 assign: Callable[[Any, str, Any], None] = setattr) -> None:
        self.node = Node(create, assign=assign)
        self._ends: list[tuple[np.ndarray, np.ndarray]] = []
        self._colors: list[tuple[int, int, int]] = []

    def clear(self) -> None:
        self._ends, self._colors = [], []

    def add(self, start: np.ndarray, end: np.ndarray, color: tuple[int, int, int]) -> None:
        self._ends.append((start, end))
        self._colors.append(color)

    def segments(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(start, end) of every arrow drawn."""
        return list(self._ends)

    def tips(self) -> Sequence[np.ndarray]:
        return [end for _, end in self._ends]

    def ends(self) -> list[np.ndarray]:
        """Every start and end point drawn (for the label layout)."""
        return [p for pair in self._ends for p in pair]

    def commit(self) -> int:
        if not self._ends:
            self.node.hide()
        else:
            self.node.show(points=np.array(self._ends, dtype=np.float32),
                           colors=np.array(self._colors, dtype=np.uint8))
        return self.node.commit()

    def remove(self) -> None:
        self.node.remove()
