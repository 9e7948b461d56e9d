/*
 * The hierarchical shot (docs/ALGORITHM.md §10a): what a receiver takes from a patch whose faces
 * hold different unshot radiance. A node of the patch's face tree (§4a) far from the receiver
 * (radius < opening * distance) is one source of its area-weighted radiance; a nearer node is
 * opened, down to single faces, whose exact point-to-triangle form factors are used. The patch's
 * exact form factor is kept as the total: the far nodes share what the near faces leave of it in
 * proportion to their point-to-point kernels, which only distribute it. Each node's visibility is
 * the weighted fraction of the shooter samples on its own faces that the receiver sees (its
 * parent's when it has none). Barnes & Hut (1986) for the opening test; Hanrahan, Salzman &
 * Aupperle (1991) for shooting from the level the receiver needs.
 */
#include <math.h>

#include "formfactor.h"
#include "geometry.h"
#include "solver.h"

/* Whether node i is one source for a receiver at p with normal n: small against its distance and
 * wholly in front of the receiver's tangent plane (a node the plane cuts is seen only in part,
 * and its part's radiance is not the node's). */
static bool node_far(const shot *sh, const shooter_frame *sf, uint32_t i, const double p[3], const double n[3])
{
    double d[3];
    sub3(sf->node_center + 3 * (size_t)i, p, d);
    double radius = sf->node_radius[i];
    return radius < sh->opening * sqrt(dot3(d, d)) && dot3(n, d) > radius;
}

bool hierarchy_needed(const patch_set *ps, const shot *sh, const shooter_frame *sf, const double p[3],
                      const double n[3])
{
    return ps->patches[sh->patch].node_count > 1 && !node_far(sh, sf, 0, p, n);
}

/* A face's exact unoccluded form factor: its triangles' together, in the shooter's geo frame. */
static double face_factor(const topology *t, uint32_t face, uint32_t geo, const double p[3], const double n[3])
{
    const face_ref *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    double sum = 0;
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        double v[9];
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        sum += ff_point_triangle(p, n, v, v + 3, v + 6);
    }
    return sum;
}

/* The point-to-point kernel of a far node: its area as if at its centre. */
static double node_kernel(const shooter_frame *sf, uint32_t node, const double p[3], const double n[3])
{
    double d[3];
    sub3(sf->node_center + 3 * (size_t)node, p, d);
    double r2 = dot3(d, d);
    double cos_r = dot3(n, d), cos_s = -dot3(sf->plane_normal, d);
    if (!(cos_r > 0 && cos_s > 0 && r2 > 0))
        return 0;
    return sf->node_area[node] * cos_r * cos_s / (ANIMRAD_PI * r2 * r2);
}

uint32_t hierarchy_cut(const topology *t, const patch_set *ps, const shot *sh, const shooter_frame *sf, uint32_t geo,
                       const double p[3], const double n[3], double factor, thread_state *own)
{
    const patch_ref *pr = &ps->patches[sh->patch];
    const patch_node *nodes = ps->nodes + pr->first_node;
    uint32_t *cut = own->cut, count = 0, far = 0, stack[64], depth = 0;
    double *value = own->cut_factor, exact = 0, approximate = 0, far_area = 0;
    stack[depth++] = 0;
    while (depth > 0) {
        uint32_t i = stack[--depth];
        if (nodes[i].left == 0) {
            value[count] = face_factor(t, ps->faces[pr->first_face + nodes[i].first], geo, p, n);
            exact += value[count];
        } else if (node_far(sh, sf, i, p, n)) {
            value[count] = node_kernel(sf, i, p, n);
            approximate += value[count];
            far_area += sf->node_area[i];
            far++;
        } else {
            stack[depth++] = nodes[i].left + 1; /* median splits of <= 256 faces: 9 levels */
            stack[depth++] = nodes[i].left;
            continue;
        }
        cut[count++] = i;
    }
    /* What the exact faces leave of the patch's exact form factor goes to the far nodes. */
    double rest = fmax(0.0, factor - exact);
    for (uint32_t k = 0; k < count && far > 0; k++) {
        uint32_t i = cut[k];
        if (nodes[i].left == 0)
            continue;
        value[k] = approximate > 0 ? rest * value[k] / approximate : rest * sf->node_area[i] / far_area;
    }
    return count;
}

/* The weighted visible fraction of node i's samples in frame slot f, its nearest ancestor's when
 * its samples weigh nothing. */
static double node_visibility(const patch_node *nodes, const uint32_t *node_samples, uint32_t i,
                              const double *weights, const uint8_t *visible, uint32_t frame_count, uint32_t f)
{
    for (;;) {
        double seen = 0, total = 0;
        for (uint32_t k = node_samples[2 * i]; k < node_samples[2 * i + 1]; k++) {
            total += weights[k];
            seen += visible[(size_t)k * frame_count + f] ? weights[k] : 0;
        }
        if (total > 0 || i == 0)
            return total > 0 ? seen / total : 0;
        i = nodes[i].parent;
    }
}

/* The far-field kernel cos_r cos_s / r^2 from a receiver at p to a point y of the shooter's plane. */
static double kernel_at(const shooter_frame *sf, const double y[3], const double p[3], const double n[3])
{
    double d[3];
    sub3(y, p, d);
    double r2 = dot3(d, d), cos_r = dot3(n, d), cos_s = -dot3(sf->plane_normal, d);
    return cos_r > 0 && cos_s > 0 && r2 > 0 ? cos_r * cos_s / (r2 * r2) : 0;
}

void hierarchy_dipole(const shot *sh, const shooter_frame *sf, uint32_t i, uint32_t j, const double p[3],
                      const double n[3], double out[3])
{
    const double *centroid = sh->node_centroid + ((size_t)i * sh->active_count + j) * 9;
    double at_center = kernel_at(sf, sf->node_center + 3 * (size_t)i, p, n);
    for (int c = 0; c < 3; c++)
        out[c] = at_center > 0 ? kernel_at(sf, centroid + 3 * c, p, n) / at_center : 1;
}

void hierarchy_deliver(const patch_set *ps, const solve_state *st, const shot *sh, const shooter_frame *sf,
                       const thread_state *own, const double p[3], const double n[3], uint32_t count,
                       uint32_t frame_count, uint32_t f, uint32_t j, double out[3])
{
    const patch_ref *pr = &ps->patches[sh->patch];
    const patch_node *nodes = ps->nodes + pr->first_node;
    const uint32_t *node_samples = st->node_samples + 2 * (size_t)pr->first_node;
    out[0] = out[1] = out[2] = 0;
    for (uint32_t k = 0; k < count; k++) {
        uint32_t i = own->cut[k];
        if (!(own->cut_factor[k] > 0))
            continue;
        double seen = own->cut_factor[k] *
                      node_visibility(nodes, node_samples, i, own->weights, own->sample_visible, frame_count, f);
        const double *radiance = sh->node_radiance + ((size_t)i * sh->active_count + j) * 3;
        double dipole[3] = {1, 1, 1};
        if (nodes[i].left != 0)
            hierarchy_dipole(sh, sf, i, j, p, n, dipole);
        for (int c = 0; c < 3; c++)
            out[c] += seen * radiance[c] * dipole[c];
    }
}
