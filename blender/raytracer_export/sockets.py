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


def follow(socket):
    """The (node, output socket) feeding ``socket``, or (None, None) when nothing does.

    Reroutes are followed, and muted nodes pass their internal link through as Blender
    does (a muted node without one leaves the socket unlinked). A link that Blender marks
    invalid or muted counts as no link.
    """
    seen = 0
    while True:
        links = [link for link in socket.links
                 if link.is_valid and not getattr(link, "is_muted", False)]
        if not links:
            return None, None
        node, out = links[0].from_node, links[0].from_socket
        if node.bl_idname == "NodeReroute":
            socket = node.inputs[0]
        elif node.mute:
            socket = _through_muted(node, out)
            if socket is None:
                return None, None
        else:
            return node, out
        seen += 1
        if seen > 10000:  # a cycle Blender would refuse to evaluate
            return None, None
