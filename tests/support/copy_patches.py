"""The copied patches of a synthesis: faces whose source coordinates continue across shared edges
(scripts/measure/seam_report.py and tests/python/test_coherent.py)."""
import numpy as np


def patch_labels(faces, corners, tolerance=1e-2):
    """Per face, the patch it belongs to (the smallest face index in it): faces joined where both
    shared corners map to the same source coordinates (within `tolerance` pixels)."""
    faces = np.asarray(faces, np.int64)
    corners = np.asarray(corners, np.float64)
    key = (np.minimum(faces, np.roll(faces, -1, axis=1)) * (faces.max() + 1) +
           np.maximum(faces, np.roll(faces, -1, axis=1))).ravel()  # half-edge c of face i: corner c -> c + 1
    order = np.argsort(key, kind="stable")
    pair = np.nonzero(key[order][1:] == key[order][:-1])[0]
    h, g = order[pair], order[pair + 1]  # the two half-edges of each interior edge
    fi, ci, fj, cj = h // 3, h % 3, g // 3, g % 3
    # The twin runs the other way: its start is h's end and its end h's start.
    same = ((np.abs(corners[fi, ci] - corners[fj, (cj + 1) % 3]).max(axis=1) < tolerance) &
            (np.abs(corners[fi, (ci + 1) % 3] - corners[fj, cj]).max(axis=1) < tolerance))
    fi, fj = fi[same], fj[same]
    label = np.arange(len(faces))
    while True:  # the smallest label spreads across continuing edges until nothing changes
        before = label.copy()
        low = np.minimum(label[fi], label[fj])
        np.minimum.at(label, fi, low)
        np.minimum.at(label, fj, low)
        label = label[label]
        if np.array_equal(label, before):
            return label
