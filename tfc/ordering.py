"""Fill-reducing elimination orders of tensor-product grids, for sparse direct solvers.

Shared by the FE body's Cholesky factors (:mod:`fem_models.cholesky`, 3-D node grids) and the
Reynolds Jacobian's LU (:mod:`tfc.airbearing.reynolds`, 2-D grids of unknowns).
"""
from __future__ import annotations

import numpy as np

__all__ = ["tensor_nested_dissection"]


def tensor_nested_dissection(node_id: np.ndarray, leaf: int = 64) -> np.ndarray:
    """Nested-dissection order of the nodes of a tensor-product grid.

    The box of nodes is split recursively at the middle node plane of its longest index
    direction; both halves are ordered first and the separator plane last, down to boxes of at
    most ``leaf`` nodes (in grid order). For a 3D grid of n nodes this bounds the fill of the
    Cholesky factor by O(n^{4/3}), for a 2D grid by O(n log n) (George's nested dissection).

    Parameters
    ----------
    node_id : ndarray (nx, ny, nz) or (nx, ny) of int
        Node number at each grid position.

    Returns
    -------
    ndarray of int
        Node numbers in elimination order (a permutation of ``node_id.ravel()``).
    """
    node_id = np.asarray(node_id)
    if node_id.ndim == 2:
        node_id = node_id[:, :, None]
    parts: list[np.ndarray] = []

    def order(box: tuple[int, ...]) -> None:
        ext = [box[2 * d + 1] - box[2 * d] for d in range(3)]
        sl = tuple(slice(box[2 * d], box[2 * d + 1]) for d in range(3))
        if ext[0] * ext[1] * ext[2] <= leaf or max(ext) < 3:
            parts.append(node_id[sl].ravel())
            return
        d = int(np.argmax(ext))
        mid = (box[2 * d] + box[2 * d + 1]) // 2
        left, right, sep = list(box), list(box), list(box)
        left[2 * d + 1] = mid
        right[2 * d] = mid + 1
        sep[2 * d], sep[2 * d + 1] = mid, mid + 1
        order(tuple(left))
        order(tuple(right))
        parts.append(node_id[tuple(slice(sep[2 * k], sep[2 * k + 1]) for k in range(3))].ravel())

    order((0, node_id.shape[0], 0, node_id.shape[1], 0, node_id.shape[2]))
    return np.concatenate(parts)
