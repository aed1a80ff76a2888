"""Links between grid solutions (:func:`families.neighbour_pairs`) against a brute force, and
their families (:func:`families.components`) against scipy's connected components."""

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse import csgraph

from octgrasp_nlp.exact.families import STEEP_FACTOR, UNIQUE_RATIO, components, neighbour_pairs


def _brute_pairs(feats, cells, grid_shape, periodic, link_cm, all_branches):
    """Each solution's nearest solution (first in index order among equals) at
    each forward neighbour, and the second nearest's distance, by loops."""
    K, P = grid_shape
    pairs = []
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        for i, (ci, cj) in enumerate(cells):
            ni, nj = ci + di, (cj + dj) % P if periodic else cj + dj
            if not (ni < K and 0 <= nj < P):
                continue
            found = [j for j in range(len(cells)) if tuple(cells[j]) == (ni, nj)]
            dist = [float(np.sqrt(np.max(np.sum((feats[j] - feats[i]) ** 2, axis=-1)))) for j in found]
            ranked = sorted(range(len(found)), key=lambda r: dist[r])  # stable: index order among equals
            if not ranked:
                continue
            d1 = dist[ranked[0]]
            d2 = dist[ranked[1]] if len(ranked) > 1 else np.inf
            steep = all_branches and d1 <= STEEP_FACTOR * link_cm and d1 <= UNIQUE_RATIO * d2
            if d1 <= link_cm or steep:
                pairs.append((i, found[ranked[0]]))
    return np.array(pairs, dtype=int).reshape(-1, 2)


@pytest.mark.parametrize("seed", range(12))
def test_neighbour_pairs_match_a_brute_force_with_ties(seed):
    """Integer features make many equal distances: the nearest is the first of
    them and the second nearest's distance is the tie's, as a stable sort
    orders them."""
    rng = np.random.default_rng(seed)
    K, P, n = 4, 5, 60
    cells = np.stack([rng.integers(0, K, n), rng.integers(0, P, n)], axis=-1)
    feats = rng.integers(0, 3, (n, 2, 3)).astype(float)
    periodic, all_branches = bool(seed % 2), bool(seed % 3 == 0)
    got = neighbour_pairs(feats, cells, (K, P), periodic, 1.5, all_branches=all_branches)
    want = _brute_pairs(feats, cells, (K, P), periodic, 1.5, all_branches)
    assert got.dtype == want.dtype and np.array_equal(got, want)
    assert len(got) > 0


def test_einsum_sums_three_squares_as_the_links_do():
    """The link kernel sums each point's squared distance as (x^2 + z^2) + y^2, which is
    np.einsum("...i,...i->...")'s order for three terms (the links were recorded with it):
    the same floats, and not those of the plain left-to-right sum."""
    rng = np.random.default_rng(3)
    diff = rng.normal(size=(4000, 2, 3)) * rng.choice([1e-3, 1.0, 30.0], size=(4000, 2, 1))
    squares = diff * diff
    einsum = np.einsum("...i,...i->...", diff, diff)
    written = squares[..., 0] + squares[..., 2]
    written += squares[..., 1]
    assert np.array_equal(einsum, written)
    assert not np.array_equal(einsum, (squares[..., 0] + squares[..., 1]) + squares[..., 2])


def test_neighbour_pairs_of_float_features_match_the_brute_force():
    """Float features (no ties): the links are the brute force's."""
    rng = np.random.default_rng(11)
    K, P, n = 6, 7, 300
    cells = np.stack([rng.integers(0, K, n), rng.integers(0, P, n)], axis=-1)
    feats = rng.normal(size=(n, 2, 3)) * 3.0
    for periodic, all_branches in ((False, True), (True, False)):
        got = neighbour_pairs(feats, cells, (K, P), periodic, 4.0, all_branches=all_branches)
        assert np.array_equal(got, _brute_pairs(feats, cells, (K, P), periodic, 4.0, all_branches))


def test_a_nan_shape_is_never_the_nearest_of_a_finite_one():
    """A NaN shape point (no such shape) ranks after every finite candidate, and links nothing."""
    cells = np.array([[0, 0], [1, 0], [1, 0], [1, 0]])
    feats = np.array([[[0.0, 0, 0]], [[np.nan, 0, 0]], [[1.0, 0, 0]], [[0.5, 0, 0]]])
    got = neighbour_pairs(feats, cells, (2, 1), False, 2.0, all_branches=True)
    assert got.tolist() == [[0, 3]]
    assert len(neighbour_pairs(feats[:2], cells[:2], (2, 1), False, 2.0, all_branches=True)) == 0


def _scipy_components(n_nodes, pairs):
    """scipy's connected components, renumbered by decreasing size (ties: by first member)."""
    graph = sparse.csr_array((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n_nodes, n_nodes))
    _, raw = csgraph.connected_components(graph, directed=False)
    _, inverse, counts = np.unique(raw, return_inverse=True, return_counts=True)
    first = np.full(len(counts), n_nodes)
    np.minimum.at(first, inverse, np.arange(n_nodes))
    rank = np.empty(len(counts), dtype=int)
    rank[np.lexsort((first, -counts))] = np.arange(len(counts))
    return rank[inverse]


@pytest.mark.parametrize("seed", range(6))
def test_components_are_scipys_numbered_by_size(seed):
    rng = np.random.default_rng(seed)
    for _ in range(50):
        n = int(rng.integers(1, 60))
        pairs = rng.integers(0, n, (int(rng.integers(0, 2 * n)), 2))
        got = components(n, pairs)
        assert np.array_equal(got, _scipy_components(n, pairs))
        sizes = np.bincount(got)
        assert np.all(np.diff(sizes) <= 0)  # 0 = largest
