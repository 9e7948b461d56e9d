/*
 * Independent parts of a scene (docs/ALGORITHM.md §11) and the ambient term (§12): the stopping
 * rule and the shooter order relative per part of a frame. Two closed rooms, one lit 1e6 times
 * brighter than the other, never exchange light; measured against the whole frame's power the dim
 * room would count as converged before its lamp is shot.
 */
#include <math.h>
#include <string.h>

#include "solver.h"

void components_reset(components *c, uint32_t mesh_count)
{
    for (uint32_t i = 0; i < mesh_count; i++) {
        c->parent[i] = i;
        c->weight[i] = 1;
    }
}

static uint32_t component_root(uint32_t *parent, uint32_t mesh_index)
{
    while (parent[mesh_index] != mesh_index) {
        parent[mesh_index] = parent[parent[mesh_index]]; /* path halving */
        mesh_index = parent[mesh_index];
    }
    return mesh_index;
}

/* The lower mesh index becomes the root, so components do not depend on the order of joins. */
void components_join(components *c, const patch_set *ps, const solve_state *st, const shot *sh)
{
    uint32_t anchor = sh->patch != UINT32_MAX ? component_root(c->parent, ps->patches[sh->patch].mesh) : UINT32_MAX;
    for (uint32_t chunk = 0; chunk < ps->chunk_count; chunk++) {
        if (!st->chunk_took[chunk])
            continue;
        uint32_t root = component_root(c->parent, ps->patches[ps->chunk_first[chunk]].mesh);
        if (anchor == UINT32_MAX || root == anchor) {
            anchor = root;
            continue;
        }
        uint32_t low = root < anchor ? root : anchor;
        c->parent[root + anchor - low] = low;
        anchor = low;
    }
}

/* A frame's sums per component, at each root's index (COMPONENT_SUMS a mesh). */
static void component_sums(components *c, uint32_t mesh_count, uint32_t frames, uint32_t frame, double *sums)
{
    memset(sums, 0, (size_t)mesh_count * COMPONENT_SUMS * sizeof *sums);
    for (uint32_t i = 0; i < mesh_count; i++) {
        size_t at = (size_t)i * frames + frame;
        double *root = sums + (size_t)component_root(c->parent, i) * COMPONENT_SUMS;
        root[SUM_RESIDUAL] += c->mesh_unshot[PARTIAL_SUMS * at];
        root[SUM_INITIAL] += c->mesh_initial[at];
        root[SUM_LEVEL] += c->mesh_level[at];
        for (int k = 0; k < 3; k++)
            root[SUM_UNSHOT + k] += c->mesh_unshot[PARTIAL_SUMS * at + 1 + k];
        for (int k = 0; k < 4; k++)
            root[SUM_AREA + k] += c->mesh_area[4 * at + k];
    }
}

/* Each mesh's shooter priority factor from per-root reference powers: 1 while at most one
 * component has power (the paper's order, exactly), else the inverse of its component's power,
 * so a dim part is shot as soon as its unshot power is as large, against its own light, as the
 * bright part's. */
static void set_component_weights(components *c, uint32_t mesh_count, const double *reference, size_t stride)
{
    uint32_t live = 0;
    for (uint32_t i = 0; i < mesh_count; i++)
        live += c->parent[i] == i && reference[i * stride] > 0;
    for (uint32_t i = 0; i < mesh_count; i++) {
        double power = reference[component_root(c->parent, i) * stride];
        c->weight[i] = live > 1 && power > 0 ? 1 / power : 1;
    }
}

/* The ambient estimate of Cohen, Chen, Wallace & Greenberg (1988): unshot power spread uniformly
 * and reflected by an average surface, for one channel. */
static double ambient_estimate(double unshot, double area, double reflected)
{
    return area > 0 ? unshot / area / (1 - reflected / area) : 0;
}

/* Frame f's largest unshot power of a mesh against its own light (§11), kept as the mesh's
 * reference: its level, or DIM_SHARE of its component's level per area times its area when it is
 * dimmer than that, times (1 - rho) / rho. Unshot power U among surfaces of reflectance rho adds
 * about U rho / (1 - rho) to them before it dies out, so that is the share of its light the mesh
 * still lacks; rho is the mesh's largest channel's area-weighted reflectance. */
static double meshes_relative(components *c, uint32_t mesh_count, uint32_t frames, uint32_t frame, const double *sums)
{
    double largest = 0;
    for (uint32_t i = 0; i < mesh_count; i++) {
        size_t at = (size_t)i * frames + frame;
        const double *root = sums + (size_t)component_root(c->parent, i) * COMPONENT_SUMS;
        const double *area = c->mesh_area + 4 * at;
        double rho = 0;
        for (int k = 1; k < 4; k++)
            rho = area[0] > 0 ? fmax(rho, area[k] / area[0]) : 0;
        double floor = root[SUM_AREA] > 0 ? DIM_SHARE * root[SUM_LEVEL] / root[SUM_AREA] * area[0] : 0;
        c->mesh_reference[at] = rho > 0 ? fmax(c->mesh_level[at], floor) * (1 - rho) / rho : 0;
        if (c->mesh_reference[at] > 0)
            largest = fmax(largest, c->mesh_unshot[PARTIAL_SUMS * at] / c->mesh_reference[at]);
    }
    return largest;
}

/* How much of its part's ambient light a mesh takes (§12): its level per area against its part's,
 * at most 1. The light still unshot reaches a part as the light so far did: a room lit through its
 * window by a far brighter outside takes the outside's unshot light in the room's proportion. */
static double dim_share(const components *c, uint32_t i, uint32_t frames, uint32_t frame, const double *root)
{
    size_t at = (size_t)i * frames + frame;
    double area = c->mesh_area[4 * at];
    if (!(area > 0) || !(root[SUM_LEVEL] > 0) || !(root[SUM_AREA] > 0))
        return 1;
    return fmin(1.0, (c->mesh_level[at] / area) / (root[SUM_LEVEL] / root[SUM_AREA]));
}

/* Frame f's largest relative residual over its components; counts the components holding power
 * and raises each root's peak power after the lights. */
static double frame_relative(const components *c, uint32_t mesh_count, const double *sums, double frame_initial,
                             uint32_t *live, double *peak)
{
    double largest = 0;
    *live = 0;
    for (uint32_t i = 0; i < mesh_count; i++) {
        const double *root = sums + (size_t)i * COMPONENT_SUMS;
        if (c->parent[i] != i)
            continue;
        if (root[SUM_INITIAL] > 0)
            largest = fmax(largest, root[SUM_RESIDUAL] / root[SUM_INITIAL]);
        else if (root[SUM_RESIDUAL] > 0 && frame_initial > 0)
            largest = fmax(largest, root[SUM_RESIDUAL] / frame_initial);
        *live += root[SUM_INITIAL] > 0 || root[SUM_RESIDUAL] > 0;
        peak[i] = fmax(peak[i], root[SUM_INITIAL]);
    }
    return largest;
}

/* After each shot: every frame's largest relative residual over its components, each mesh's
 * ambient term (over its own component while more than one holds power: the bright part's
 * unshot light cannot reach the dim one; a mesh in no such component gets none), and the
 * simultaneous solve's priority factors (against each component's largest power after the
 * lights). A component without power after the lights cannot hold unshot power (light reaches a
 * mesh only by joining it to the shooter's component); if it ever did, it is measured against
 * the frame. */
void components_update(components *c, const topology *t, solve_state *st)
{
    uint32_t meshes = t->mesh_count;
    double *sums = c->scratch, *peak = c->scratch + (size_t)meshes * COMPONENT_SUMS;
    memset(peak, 0, meshes * sizeof *peak);
    for (uint32_t f = 0; f < t->frames; f++) {
        component_sums(c, meshes, t->frames, f, sums);
        uint32_t live;
        st->part_relative[f] = frame_relative(c, meshes, sums, st->initial[f], &live, peak);
        st->relative[f] = fmax(st->part_relative[f], meshes_relative(c, meshes, t->frames, f, sums));
        for (uint32_t i = 0; i < meshes; i++) {
            double *ambient = c->mesh_ambient + ((size_t)i * t->frames + f) * 3;
            const double *root = sums + (size_t)component_root(c->parent, i) * COMPONENT_SUMS;
            bool powered = root[SUM_INITIAL] > 0 || root[SUM_RESIDUAL] > 0;
            double share = dim_share(c, i, t->frames, f, root);
            for (int k = 0; k < 3; k++) {
                if (live <= 1)
                    ambient[k] = share * ambient_estimate(st->unshot_sum[3 * f + k], st->area_total[f],
                                                          st->rho_average[3 * f + k] * st->area_total[f]);
                else
                    ambient[k] = powered ? share * ambient_estimate(root[SUM_UNSHOT + k], root[SUM_AREA],
                                                                    root[SUM_REFLECTED + k])
                                         : 0;
            }
        }
    }
    set_component_weights(c, meshes, peak, 1);
}

void components_frame_weights(components *c, const topology *t, uint32_t frame)
{
    component_sums(c, t->mesh_count, t->frames, frame, c->scratch);
    set_component_weights(c, t->mesh_count, c->scratch + SUM_INITIAL, COMPONENT_SUMS);
}
