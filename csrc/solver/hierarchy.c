/*
 * The hierarchical shot (docs/ALGORITHM.md §10a): what a receiver takes from a patch whose faces
 * hold different unshot radiance.
 *
 * Form factors. A node of the patch's face tree (§4a) far from the receiver (radius < opening *
 * distance, wholly in front of the receiver's tangent plane) is one source of its area-weighted
 * radiance, its power's offset from its centre corrected to first order (the kernel at the power's
 * centre); a nearer node is opened, down to single faces, whose exact point-to-triangle form
 * factors are used. The patch's exact form factor is kept as the total: the far nodes share what
 * the near faces leave of it in proportion to their point-to-point kernels, which only distribute
 * it (Barnes & Hut 1986 for the opening test; Hanrahan, Salzman & Aupperle 1991 for shooting from
 * the level the receiver needs).
 *
 * Visibility. Each node of the cut sends `samples` rays, spread over its faces' samples; a node
 * whose rays disagree in any frame (a shadow's edge crosses it) is replaced by its children with
 * rays of their own, down to single faces, which then have as many rays as a face shooting alone.
 * The children trace in the frames where the node's rays disagreed; in the others the node's
 * verdict stands for them. So penumbrae get the rays of single-face shooting in the frames that
 * have them, and a receiver that sees the whole patch, or none of it, pays for one node. The same
 * rays in every frame: no noise between frames. The cut
 * and its rays depend on the geometry alone, not on the light the nodes carry, so the patch's
 * later shots take them from its kept links (links.c).
 */
#include <math.h>
#include <string.h>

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

/* The normal node i faces along: the plane's, or a curved cluster's node's own. */
static const double *node_normal(const shooter_frame *sf, uint32_t i)
{
    return sf->curved ? sf->node_normal + 3 * (size_t)i : sf->plane_normal;
}

/* The far-field kernel cos_r cos_s / r^2 from a receiver at p to a point y of node i. */
static double kernel_at(const shooter_frame *sf, uint32_t i, const double y[3], const double p[3], const double n[3])
{
    double d[3];
    sub3(y, p, d);
    double r2 = dot3(d, d), cos_r = dot3(n, d), cos_s = -dot3(node_normal(sf, i), d);
    return cos_r > 0 && cos_s > 0 && r2 > 0 ? cos_r * cos_s / (r2 * r2) : 0;
}

/* The point-to-point kernel of a node: its area as if at its centre. */
static double node_kernel(const shooter_frame *sf, uint32_t node, const double p[3], const double n[3])
{
    return sf->node_area[node] * kernel_at(sf, node, sf->node_center + 3 * (size_t)node, p, n) / ANIMRAD_PI;
}

/* The nodes the receiver takes the shot from, with their unoccluded form factors summing to factor
 * (the patch's); returns their count. */
static uint32_t hierarchy_cut(const topology *t, const patch_set *ps, const shot *sh, const shooter_frame *sf,
                              uint32_t geo, const double p[3], const double n[3], double factor, thread_state *own)
{
    const patch_ref *pr = &ps->patches[sh->patch];
    const patch_node *nodes = ps->nodes + pr->first_node;
    uint32_t *cut = own->cut, count = 0, far = 0, stack[64], depth = 0;
    double *value = own->cut_factor, exact = 0, approximate = 0, far_area = 0;
    if (pr->node_count == 1 || node_far(sh, sf, 0, p, n)) { /* the patch as one source */
        cut[0] = 0;
        value[0] = factor;
        return 1;
    }
    stack[depth++] = 0;
    while (depth > 0) {
        uint32_t i = stack[--depth];
        if (nodes[i].left == 0) {
            value[count] = face_factor(t, ps->faces[pr->first_face + nodes[i].first], geo, p, n);
            exact += value[count];
            own->form_factors++;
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
        if (nodes[i].left != 0)
            value[k] = approximate > 0 ? rest * value[k] / approximate : rest * sf->node_area[i] / far_area;
    }
    return count;
}

/* The weights of cut node k's `samples` rays (slots k * samples .. + samples) and their sum. Ray i
 * goes to sample i of the face holding the i-th of `samples` even steps over the node's faces, so
 * the rays spread over the node and over the faces' own stratified points (a single face takes
 * exactly its own samples). Every node sends them all, whatever light it carries: the cut and its
 * rays are then the same in every shot of the patch, and are kept (links.c). */
static void node_rays(const patch_node *nodes, const shooter_frame *sf, uint32_t samples, const double p[3],
                      const double n[3], uint32_t k, thread_state *own)
{
    const patch_node *node = &nodes[own->cut[k]];
    double sample_area = sf->node_area[own->cut[k]] / samples, total = 0;
    for (uint32_t i = 0; i < samples; i++) {
        size_t ray = (size_t)k * samples + i;
        uint32_t face = node->first + (uint32_t)(((uint64_t)2 * i + 1) * node->count / (2 * (uint64_t)samples));
        uint32_t sample = face * samples + i;
        own->ray_sample[ray] = sample;
        own->weights[ray] = ff_disk_sample(p, n, sf->points + 3 * (size_t)sample, sf->normals + 3 * (size_t)sample,
                                           sample_area);
        total += own->weights[ray];
    }
    own->cut_weight[k] = total;
}

/* Whether a node's rays disagree in a frame slot: some of their weight got through, not all. */
static bool partly_seen(double seen, double weight)
{
    return seen > 0 && seen < weight;
}

/* Whether cut node k's rays disagree in any of the frame slots. */
static bool partly_visible(const thread_state *own, uint32_t k, uint32_t frame_count)
{
    for (uint32_t f = 0; f < frame_count; f++)
        if (partly_seen(own->visible[(size_t)k * frame_count + f], own->cut_weight[k]))
            return true;
    return false;
}

/* Replaces cut node k by its children (the right one appended at *count), sharing its form factor
 * as their exact ones do when both are faces, else as their kernels do. */
static void split_cut_node(const topology *t, const patch_set *ps, const shot *sh, const shooter_frame *sf,
                           uint32_t geo, const double p[3], const double n[3], uint32_t k, uint32_t *count,
                           thread_state *own)
{
    const patch_ref *pr = &ps->patches[sh->patch];
    const patch_node *nodes = ps->nodes + pr->first_node;
    uint32_t a = nodes[own->cut[k]].left, b = a + 1;
    double va, vb;
    if (nodes[a].left == 0 && nodes[b].left == 0) {
        va = face_factor(t, ps->faces[pr->first_face + nodes[a].first], geo, p, n);
        vb = face_factor(t, ps->faces[pr->first_face + nodes[b].first], geo, p, n);
        own->form_factors += 2;
    } else {
        va = node_kernel(sf, a, p, n);
        vb = node_kernel(sf, b, p, n);
    }
    if (!(va + vb > 0)) {
        va = sf->node_area[a];
        vb = sf->node_area[b];
    }
    double factor = own->cut_factor[k];
    own->cut[k] = a;
    own->cut_factor[k] = factor * va / (va + vb);
    own->cut[*count] = b;
    own->cut_factor[*count] = factor * vb / (va + vb);
    (*count)++;
}

/* Per channel, how much more a receiver at p takes from node i in active frame j than if its power
 * sat at the node's centre: the kernel at the power's centre over the kernel at the centre,
 * at_center. */
static void dipole_factor(const shot *sh, const shooter_frame *sf, uint32_t i, uint32_t j, const double p[3],
                          const double n[3], double at_center, double out[3])
{
    const double *centroid = sh->node_centroid + ((size_t)i * sh->active_count + j) * 9;
    for (int c = 0; c < 3; c++)
        out[c] = at_center > 0 ? kernel_at(sf, i, centroid + 3 * c, p, n) / at_center : 1;
}

/* Cut node k's visible form factor in each frame slot, as link entry k: one value when all slots
 * agree, else a run over the frames in own->cut_pool (0 where not traced). */
static void cut_entry(thread_state *own, const receiver_rays *rr, uint32_t k, uint32_t frames, link_entry *entry)
{
    uint32_t n = rr->frame_count;
    float *values = own->cut_values;
    bool uniform = true;
    for (uint32_t j = 0; j < n; j++) {
        values[j] = (float)(own->cut_factor[k] * (own->visible[(size_t)k * n + j] / own->cut_weight[k]));
        uniform = uniform && values[j] == values[0];
    }
    entry->node = own->cut[k];
    if (uniform) {
        entry->value.seen = values[0];
        return;
    }
    size_t first = (size_t)k * link_run_capacity(frames);
    link_run_encode((float)own->cut_factor[k], values, rr->frame_numbers, n, frames, own->cut_pool + first);
    entry->node |= LINK_PER_FRAME;
    entry->value.pool = (uint32_t)first;
}

/* Replaces cut node k, whose rays disagree in some frame slots, by its children, and traces their
 * rays in those slots alone. In every other slot the node's verdict (all its rays through, or none)
 * stands for both children, as it stood for the node: a moving object crossing the node in a few
 * frames costs rays in those frames only. */
static void refine_cut_node(const topology *t, const patch_set *ps, const shot *sh, const shooter_frame *sf,
                            uint32_t geo, uint32_t samples, const receiver_rays *rr, uint32_t k, uint32_t *count,
                            thread_state *own)
{
    const patch_node *nodes = ps->nodes + ps->patches[sh->patch].first_node;
    uint32_t n = rr->frame_count, right = *count;
    double *parent = own->split_seen, parent_weight = own->cut_weight[k];
    memcpy(parent, own->visible + (size_t)k * n, n * sizeof *parent);
    receiver_rays partial = *rr;
    memset(own->split_frames, 0, own->query.mask_words * sizeof *own->split_frames);
    for (uint32_t j = 0; j < n; j++)
        if (partly_seen(parent[j], parent_weight))
            frame_mask_add(own->split_frames, rr->frame_numbers[j]);
    partial.frames = own->split_frames;
    split_cut_node(t, ps, sh, sf, geo, rr->point, rr->normal, k, count, own);
    node_rays(nodes, sf, samples, rr->point, rr->normal, k, own);
    node_rays(nodes, sf, samples, rr->point, rr->normal, right, own);
    trace_rays(t, own, &partial, sf->targets, own->ray_sample, k * samples, samples, samples);
    trace_rays(t, own, &partial, sf->targets, own->ray_sample, right * samples, samples, samples);
    for (uint32_t j = 0; j < n; j++) {
        if (partly_seen(parent[j], parent_weight))
            continue;
        own->visible[(size_t)k * n + j] = parent[j] > 0 ? own->cut_weight[k] : 0;
        own->visible[(size_t)right * n + j] = parent[j] > 0 ? own->cut_weight[right] : 0;
    }
}

uint32_t hierarchy_link(const topology *t, const patch_set *ps, const solve_state *st, const shot *sh,
                        const shooter_frame *sf, uint32_t geo, const receiver_rays *rr, thread_state *own)
{
    const patch_node *nodes = ps->nodes + ps->patches[sh->patch].first_node;
    uint32_t samples = st->samples, n = rr->frame_count;
    uint32_t count = hierarchy_cut(t, ps, sh, sf, geo, rr->point, rr->normal, rr->factor, own);
    for (uint32_t k = 0; k < count; k++)
        node_rays(nodes, sf, samples, rr->point, rr->normal, k, own);
    trace_rays(t, own, rr, sf->targets, own->ray_sample, 0, count * samples, samples);
    /* Split wherever a shadow's edge crosses a node, in cut order: deterministic. */
    for (uint32_t k = 0; k < count; k++)
        while (nodes[own->cut[k]].left != 0 && partly_visible(own, k, n))
            refine_cut_node(t, ps, sh, sf, geo, samples, rr, k, &count, own);
    uint32_t kept = 0;
    for (uint32_t k = 0; k < count; k++)
        if (own->cut_factor[k] > 0 && own->cut_weight[k] > 0)
            cut_entry(own, rr, k, t->frames, &own->cut_entries[kept++]);
    return kept;
}

void hierarchy_apply(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, const link_record *rec,
                     const link_entry *entries, const uint32_t *pool)
{
    const patch_node *nodes = ps->nodes + ps->patches[sh->patch].first_node;
    uint32_t n = sh->active_count, r = rec->receiver;
    bool all = rec->frame == LINK_ALL_FRAMES;
    uint32_t first = all ? 0 : sh->frame_slot[rec->frame], end = all ? n : first + 1;
    if (first == UINT32_MAX)
        return;
    /* A record of every frame is a static pair: one receiver point, one shooter geometry. */
    size_t row = receiver_row(sh->share, r), slot = receiver_slot(t, r, sh->active_frames[first]);
    const double *p = t->receiver_point + 3 * slot, *normal = t->receiver_normal + 3 * slot;
    const shooter_frame *sf = &b->shooter[sh->shooter_static ? 0 : first];
    double *out = b->contrib + (row * n + first) * 3;
    memset(out, 0, (size_t)(end - first) * 3 * sizeof *out);
    /* Node by node, each frame adding in cut order: the sums of a traced shot. A hidden node adds
     * nothing (the sums start at +0 and so never become -0: skipping a zero term changes no bit). */
    for (uint32_t k = 0; k < rec->count; k++) {
        const link_entry *e = &entries[k];
        uint32_t i = e->node & ~LINK_PER_FRAME;
        bool leaf = nodes[i].left == 0, per_frame = e->node & LINK_PER_FRAME;
        double at_center = leaf ? 0 : kernel_at(sf, i, sf->node_center + 3 * (size_t)i, p, normal);
        link_run_reader run = link_run_reader_init(per_frame ? pool + e->value.pool : NULL, t->frames);
        for (uint32_t j = first; j < end; j++) {
            double seen = per_frame ? link_run_value(&run, sh->active_frames[j]) : e->value.seen;
            if (seen == 0)
                continue;
            const double *radiance = sh->node_radiance + ((size_t)i * n + j) * 3;
            double dipole[3] = {1, 1, 1};
            if (!leaf)
                dipole_factor(sh, sf, i, j, p, normal, at_center, dipole);
            for (int c = 0; c < 3; c++)
                out[3 * (size_t)(j - first) + c] += seen * radiance[c] * dipole[c];
        }
    }
}
