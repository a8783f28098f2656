"""Node sockets by identifier, and the node that feeds a socket as Blender evaluates it.

Blender 5's ``node.inputs["X"]`` looks a socket up by its *name*, which is neither unique
(the Mix node has three inputs named "A") nor stable (the Mix Shader's "Fac" is named
"Factor"). The identifier is both, so every lookup here goes by identifier.
"""


class MissingSocket(KeyError):
    """A node has no socket with the identifier the exporter expected."""

    def __init__(self, node, identifier, kind="input"):
        super().__init__(f"{node.bl_idname} '{node.name}' has no {kind} socket "
                         f"'{identifier}'")


def inp(node, identifier):
    """The input socket with ``identifier``; MissingSocket when the node has none."""
    sock = inp_get(node, identifier)
    if sock is None:
        raise MissingSocket(node, identifier)
    return sock


def inp_get(node, identifier):
    """The input socket with ``identifier``, or None."""
    for sock in node.inputs:
        if sock.identifier == identifier:
            return sock
    return None


def out_get(node, identifier):
    """The output socket with ``identifier``, or None."""
    for sock in node.outputs:
        if sock.identifier == identifier:
            return sock
    return None


def _through_muted(node, out):
    """The input a muted node passes to ``out`` (its internal link), or None."""
    for link in node.internal_links:
        if link.to_socket.identifier == out.identifier:
            return link.from_socket
    return None


class _Seen:
    """A node or socket seen through the node-group instances ``path`` (outermost first):
    it forwards every attribute to the Blender object, and follows links across group
    boundaries (see :func:`follow`). With an empty path it is the object itself."""

    __slots__ = ("_obj", "_path")

    def __init__(self, obj, path):
        object.__setattr__(self, "_obj", obj)
        object.__setattr__(self, "_path", path)

    def __getattr__(self, name):
        return getattr(self._obj, name)

    def __setattr__(self, name, value):
        setattr(self._obj, name, value)

    def __eq__(self, other):
        return isinstance(other, _Seen) and self._obj == other._obj and self._path == other._path

    def __hash__(self):
        return hash((self._obj.as_pointer(), tuple(g.as_pointer() for g in self._path)))

    def __iter__(self):
        return iter(self._obj)


class SeenNode(_Seen):
    """A node inside node groups: named by its path (``Group/Inner``), so that each instance
    of a group is a node of its own; its sockets are seen through the same groups."""

    __slots__ = ()

    @property
    def name(self):
        return "/".join([g.name for g in self._path] + [self._obj.name])

    @property
    def inputs(self):
        return [SeenSocket(s, self._path) for s in self._obj.inputs]

    @property
    def outputs(self):
        return [SeenSocket(s, self._path) for s in self._obj.outputs]


class SeenSocket(_Seen):
    """A socket inside node groups. Its ``default_value`` is what Blender evaluates when it is
    fed only by a Group Input: the group node's input, where that is unlinked."""

    __slots__ = ()

    @property
    def node(self):
        return SeenNode(self._obj.node, self._path)

    @property
    def default_value(self):
        outer = None if self._obj.is_output else _group_source(self)
        if outer is None:
            return self._obj.default_value
        value = outer.default_value
        if self._obj.type in ("RGBA", "VECTOR") and isinstance(value, (int, float)):
            return (value, value, value, 1.0) if self._obj.type == "RGBA" else (value,) * 3
        if self._obj.type == "VALUE" and not isinstance(value, (int, float)):
            return sum(list(value)[:3]) / 3.0
        return value


def _seen(obj, path):
    return obj if isinstance(obj, _Seen) else SeenSocket(obj, path)


def _group_output(tree):
    outputs = [n for n in tree.nodes if n.bl_idname == "NodeGroupOutput"]
    active = [n for n in outputs if getattr(n, "is_active_output", False)]
    return (active or outputs or [None])[0]


def _group_source(socket):
    """The unlinked socket of a group node whose value reaches ``socket`` through Group Input
    nodes (and reroutes), or None when ``socket`` is not fed that way."""
    node, out = _walk(socket, stop_at_group_input=True)
    return out if node == "GROUP_INPUT" else None


def follow(socket):
    """The (node, output socket) feeding ``socket``, or (None, None) when nothing does.

    Reroutes are followed, and muted nodes pass their internal link through as Blender
    does (a muted node without one leaves the socket unlinked). A link that Blender marks
    invalid or muted counts as no link. Node groups are seen through: a group node's output
    is the link into its Group Output, and a Group Input's output is the group node's input
    (an unlinked one gives its value, see :class:`SeenSocket`). The node and socket come
    back as :class:`SeenNode` and :class:`SeenSocket`.
    """
    node, out = _walk(socket, stop_at_group_input=False)
    return (node, out) if node != "GROUP_INPUT" else (None, None)


def _walk(socket, stop_at_group_input):
    socket = _seen(socket, ())
    path, raw = socket._path, socket._obj
    for _ in range(10000):  # more steps: a cycle Blender would refuse to evaluate
        links = [link for link in raw.links
                 if link.is_valid and not getattr(link, "is_muted", False)]
        if not links:
            return None, None
        node, out = links[0].from_node, links[0].from_socket
        if node.bl_idname == "NodeReroute":
            raw = node.inputs[0]
        elif node.mute:
            raw = _through_muted(node, out)
            if raw is None:
                return None, None
        elif node.bl_idname == "NodeGroupInput":
            if not path:
                return None, None
            outer, path = path[-1], path[:-1]
            raw = inp_get(outer, out.identifier)
            if raw is None:
                return None, None
            if not raw.is_linked and stop_at_group_input:
                return "GROUP_INPUT", SeenSocket(raw, path)
        elif node.bl_idname == "ShaderNodeGroup":
            inner = _group_output(node.node_tree) if node.node_tree is not None else None
            raw = inp_get(inner, out.identifier) if inner is not None else None
            if raw is None:
                return None, None
            path = path + (node,)
        else:
            return SeenNode(node, path), SeenSocket(out, path)
    return None, None
