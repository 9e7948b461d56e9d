/*
 * The face tree of a shooting patch (docs/ALGORITHM.md §4a): a binary tree over the patch's faces,
 * split at the median of their first-frame centroids along the longest axis of their box, so a
 * node is a compact cluster of neighbouring faces. The patch's faces are reordered so every node
 * is a contiguous run of them (and of its triangles and shooter samples); its leaves are the
 * single faces, which keep their own unshot radiance (the hierarchical shot of §10a).
 */
#include <math.h>
#include <stdlib.h>

#include "geometry.h"
#include "solver.h"

typedef struct keyed_face {
    double key;
    uint32_t face;
} keyed_face;

static int compare_keyed(const void *a, const void *b)
{
    const keyed_face *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face); /* ties by face: deterministic */
}

/* A face's area-weighted centroid in the first frame. */
static void face_centroid(const topology *t, uint32_t face, double out[3])
{
    const face_ref *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    double area = 0;
    out[0] = out[1] = out[2] = 0;
    for (uint32_t j = 0; j < fr->tri_count; j++) {
        double v[9], normal[3];
        triangle_corners_double(m, 0, t->face_tris[fr->first_tri + j], v);
        double a = triangle_normal(v, normal);
        for (int k = 0; k < 3; k++)
            out[k] += a * (v[k] + v[3 + k] + v[6 + k]) / 3;
        area += a;
    }
    for (int k = 0; k < 3; k++)
        out[k] = area > 0 ? out[k] / area : 0;
}

/* Splits faces[first .. first + count) (patch positions) under node `index`, children allocated in
 * pairs from *next. centroids and keyed are scratch indexed by patch position. */
static void split_node(patch_node *nodes, uint32_t index, uint32_t *faces, const double *centroids,
                       keyed_face *keyed, uint32_t *next)
{
    patch_node *node = &nodes[index];
    node->left = 0;
    if (node->count == 1)
        return;
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = centroids[3 * (size_t)node->first + k];
    for (uint32_t q = node->first; q < node->first + node->count; q++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], centroids[3 * (size_t)q + k]);
            hi[k] = fmax(hi[k], centroids[3 * (size_t)q + k]);
        }
    int axis = 0;
    for (int k = 1; k < 3; k++)
        if (hi[k] - lo[k] > hi[axis] - lo[axis])
            axis = k;
    for (uint32_t q = 0; q < node->count; q++)
        keyed[q] = (keyed_face){centroids[3 * (size_t)(node->first + q) + axis], faces[node->first + q]};
    qsort(keyed, node->count, sizeof *keyed, compare_keyed);
    for (uint32_t q = 0; q < node->count; q++)
        faces[node->first + q] = keyed[q].face;
    uint32_t half = node->count / 2, left = *next;
    *next += 2;
    node->left = left;
    nodes[left] = (patch_node){.first = node->first, .count = half, .parent = index};
    nodes[left + 1] = (patch_node){.first = node->first + half, .count = node->count - half, .parent = index};
}

bool patch_tree_build(patch_set *ps, const topology *t, patch_ref *p, uint32_t *next_node)
{
    p->first_node = *next_node;
    p->node_count = p->face_count ? 2 * p->face_count - 1 : 0;
    patch_node *nodes = ps->nodes + p->first_node;
    *next_node += p->node_count;
    if (p->face_count == 0)
        return true;
    nodes[0] = (patch_node){.first = 0, .count = p->face_count, .parent = 0};
    uint32_t *faces = ps->faces + p->first_face;
    double *centroids = malloc(3 * sizeof(double) * p->face_count);
    keyed_face *keyed = malloc(sizeof *keyed * p->face_count);
    if (!centroids || !keyed) {
        free(centroids);
        free(keyed);
        return false;
    }
    uint32_t next = 1;
    /* Nodes are split in index order, so a parent's faces are ordered before its children split;
     * the centroids are taken again for each node's range in its new order. */
    for (uint32_t index = 0; index < p->node_count; index++) {
        for (uint32_t q = nodes[index].first; q < nodes[index].first + nodes[index].count; q++)
            face_centroid(t, faces[q], centroids + 3 * (size_t)q);
        split_node(nodes, index, faces, centroids, keyed, &next);
    }
    free(centroids);
    free(keyed);
    return true;
}
