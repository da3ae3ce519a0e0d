"""Last stage: adjacency through shared arcs, and labels propagated across them.

Crossing an arc of circle ``c`` from outside to inside adds ``c``'s poses to the label.  Each
connected part of the face graph is seeded with the exact circle test at a pose centre
lying in it (robust: pose centres are far from circles).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from rearrange.geometry.region_graph.records import Circles, Frame, Subdivision
from rearrange.geometry.region_graph.shapes import face_polygon


def labels_and_adjacency(
    frame: Frame, circles: Circles, sub: Subdivision, n_faces: int, pose_face: list[int]
) -> tuple[list[int], list[tuple[int, ...]]]:
    """Per face, its label (bit mask of covering poses) and its neighbouring faces.

    ``sub`` is the subdivision in the construction frame (rotation 0).
    """
    nf = n_faces
    if nf == 0:
        return [], []
    he_final = sub.he_face
    arcs = np.flatnonzero(sub.e_circle >= 0)
    f_in = he_final[2 * arcs]  # left of the CCW half-edge: inside the circle
    f_out = he_final[2 * arcs + 1]
    ok = (f_in >= 0) & (f_out >= 0) & (f_in != f_out)
    f_in, f_out, circ = f_in[ok], f_out[ok], sub.e_circle[arcs[ok]]
    key = np.minimum(f_in, f_out) * nf + np.maximum(f_in, f_out)
    _, first = np.unique(key, return_index=True)
    fa, fb, fc = f_in[first], f_out[first], circ[first]
    # directed copies: (outside -> inside) enters circle c, (inside -> outside) leaves it
    src = np.concatenate([fb, fa])
    dst = np.concatenate([fa, fb])
    enter = np.concatenate([np.ones(len(fa), bool), np.zeros(len(fa), bool)])
    dcirc = np.concatenate([fc, fc])
    order = np.lexsort((dst, src))
    src, dst, enter, dcirc = src[order], dst[order], enter[order], dcirc[order]
    indptr = np.r_[0, np.cumsum(np.bincount(src, minlength=nf))].tolist()
    dst_list = dst.tolist()
    neighbors = [tuple(dst_list[indptr[i] : indptr[i + 1]]) for i in range(nf)]
    frame.deadline.check()
    graph = coo_matrix((np.ones(len(src)), (src, dst)), shape=(nf, nf)).tocsr()
    n_parts, part = connected_components(graph, directed=False)
    seed_of_part = np.full(n_parts, -1, np.int64)
    seed_pose = np.full(n_parts, -1, np.int64)
    for p, f in enumerate(pose_face):
        if f >= 0 and seed_of_part[part[f]] < 0:
            seed_of_part[part[f]] = f
            seed_pose[part[f]] = p
    labels = [0] * nf
    masks = circles.circle_mask
    dkey = src * nf + dst
    for k in range(n_parts):
        seed = int(seed_of_part[k])
        if seed < 0:
            seed = int(np.flatnonzero(part == k)[0])
            # a free-space part holding no pose: the exact test at a point inside
            q = face_polygon(sub, seed).point_on_surface()
            point = np.array([q.x, q.y])
        else:
            point = frame.poses[seed_pose[k]]
        labels[seed] = exact_label(circles, point)
        nodes, pred = breadth_first_order(graph, seed, directed=False)
        nodes = nodes[1:]
        parents = pred[nodes]
        idx = np.searchsorted(dkey, parents * nf + nodes)
        for f, par, c, ent in zip(
            nodes.tolist(),
            parents.tolist(),
            dcirc[idx].tolist(),
            enter[idx].tolist(),
            strict=True,
        ):
            labels[f] = (labels[par] | masks[c]) if ent else (labels[par] & ~masks[c])
    return labels, neighbors


def exact_label(circles: Circles, point: np.ndarray) -> int:
    """The poses whose circle holds ``point`` (construction frame), by direct distance."""
    p = np.asarray(point, dtype=float).reshape(2)
    d = np.hypot(circles.centers[:, 0] - p[0], circles.centers[:, 1] - p[1])
    mask = 0
    for c in np.flatnonzero(d < circles.radii).tolist():
        mask |= circles.circle_mask[c]
    return mask
