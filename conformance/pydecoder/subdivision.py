"""The level-1 subdivision of spec/reconstruction.md section 4.1: numbering of new vertices and
midpoints, child triangles, midpoint positions (float32, in the order written) and UVs."""

import numpy as np

from recon import F32, ZERO

HALF = F32(0.5)


class Topology:
    pass


def topology(triangles, weld):
    """New vertices in first-visit order of edges (a, b), (b, c), (c, a) of each triangle;
    midpoints in first-visit order of weld edges."""
    V = len(weld)
    edge_vertex, weld_edge = {}, {}
    edges, midpoint_of, weld_edges = [], [], []
    out = np.empty((4 * len(triangles), 3), dtype=np.int64)
    w = [int(x) for x in weld]

    def new_vertex(a, b):
        key = (a, b) if a < b else (b, a)
        j = edge_vertex.get(key)
        if j is None:
            j = edge_vertex[key] = len(edges)
            ra, rb = w[a], w[b]
            wkey = (ra, rb) if ra < rb else (rb, ra)
            e = weld_edge.get(wkey)
            if e is None:
                e = weld_edge[wkey] = len(weld_edges)
                weld_edges.append(wkey)
            edges.append(key)
            midpoint_of.append(e)
        return V + j

    for t, (a, b, c) in enumerate(triangles.tolist()):
        ab, bc, ca = new_vertex(a, b), new_vertex(b, c), new_vertex(c, a)
        out[4 * t:4 * t + 4] = [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    st = Topology()
    st.V = V
    st.edges = np.array(edges, dtype=np.int64).reshape(-1, 2)
    st.weld_edges = np.array(weld_edges, dtype=np.int64).reshape(-1, 2)
    st.midpoint_of = np.array(midpoint_of, dtype=np.int64)
    st.triangles = out.astype(triangles.dtype)
    return st


def positions(st, P, n, r, h):
    """P: displaced positions, n: the section 4 normals used for the displacement."""
    u, w = st.weld_edges[:, 0], st.weld_edges[:, 1]
    m = [(P[u, j] + P[w, j]) * HALF for j in range(3)]
    s = [n[u, j] + n[w, j] for j in range(3)]
    l = (s[0] * s[0] + s[1] * s[1]) + s[2] * s[2]
    ok = (l > ZERO) & np.isfinite(l)
    with np.errstate(invalid="ignore", divide="ignore"):
        sq = np.sqrt(l)
        d = [np.where(ok, s[j] / sq, ZERO).astype(np.float32) for j in range(3)]
    dist = r.astype(np.float32) * h
    Q = np.stack([m[j] + dist * d[j] for j in range(3)], axis=1).astype(np.float32)
    return np.concatenate([P.astype(np.float32), Q[st.midpoint_of]]).astype(np.float32)


def uvs(st, uv):
    a, b = st.edges[:, 0], st.edges[:, 1]
    mid = np.stack([(uv[a, j] + uv[b, j]) * HALF for j in range(2)], axis=1).astype(np.float32)
    return np.concatenate([uv.astype(np.float32), mid]).astype(np.float32)


def output_weld(st, weld):
    """weld' of the output: weld[v] for v < V; for new vertex V + j the smallest new vertex with
    the same weld edge (the first edge of that weld edge in visiting order)."""
    first = np.full(len(st.weld_edges), -1, dtype=np.int64)
    for j, e in enumerate(st.midpoint_of.tolist()):
        if first[e] < 0:
            first[e] = j
    return np.concatenate([np.asarray(weld, dtype=np.int64), st.V + first[st.midpoint_of]])
