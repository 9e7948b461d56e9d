/*
 * Shooter samples (docs/ALGORITHM.md §6): stratified points of every patch, fixed in barycentric
 * coordinates from the first frame's triangle areas, so the same points of a patch are used in
 * every frame (a moving shooter carries its samples with it). Sorted by face, so each node of the
 * patch's face tree (§4a) sees its own samples as one run.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "formfactor.h"
#include "geometry.h"
#include "solver.h"

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/* Stable counting sort of one patch's samples by slot; count has face_count + 1 entries. */
static void sort_by_slot(sample_ref *samples, uint32_t n, uint32_t face_count, uint32_t *count, sample_ref *scratch)
{
    memset(count, 0, ((size_t)face_count + 1) * sizeof *count);
    for (uint32_t k = 0; k < n; k++)
        count[samples[k].slot + 1]++;
    for (uint32_t q = 0; q < face_count; q++)
        count[q + 1] += count[q];
    for (uint32_t k = 0; k < n; k++)
        scratch[count[samples[k].slot]++] = samples[k];
    memcpy(samples, scratch, n * sizeof *samples);
}

/* Each node's run of samples: those whose face lies in the node's range of the patch's faces. */
static void node_ranges(const patch_ref *pr, const patch_node *nodes, const sample_ref *samples, uint32_t n,
                        uint32_t *out)
{
    for (uint32_t i = 0; i < pr->node_count; i++) {
        uint32_t first = 0, end;
        while (first < n && samples[first].slot < nodes[i].first)
            first++;
        for (end = first; end < n && samples[end].slot < nodes[i].first + nodes[i].count; end++)
            ;
        out[2 * (size_t)i] = first;
        out[2 * (size_t)i + 1] = end;
    }
}

bool samples_build(const topology *t, const patch_set *ps, uint32_t samples, uint32_t seed, sample_ref *out,
                   uint32_t *node_samples)
{
    uint32_t *count = malloc(((size_t)ps->max_faces + 1) * sizeof *count);
    sample_ref *scratch = malloc((size_t)samples * sizeof *scratch);
    if (!count || !scratch) {
        free(count);
        free(scratch);
        return false;
    }
    for (uint32_t p = 0; p < ps->count; p++) {
        const patch_ref *pr = &ps->patches[p];
        double total = ps->area[ps->area_first[p]];
        if (pr->tri_count == 0 || !(total > 0))
            continue;
        const mesh *m = &t->scene_meshes[pr->mesh];
        uint64_t h = splitmix64(((uint64_t)seed << 32) ^ p);
        double shift_u = (double)(h >> 11) * 0x1.0p-53;
        double shift_v = (double)(splitmix64(h) >> 11) * 0x1.0p-53;
        for (uint32_t k = 0; k < samples; k++) {
            double u, v, below = 0, area = 0;
            ff_sample_point(k, samples, shift_u, shift_v, &u, &v);
            uint32_t j = 0, slot = 0, slot_end = t->faces[ps->faces[pr->first_face]].tri_count;
            for (; j < pr->tri_count; j++) { /* the triangle whose share of the area holds u */
                while (j >= slot_end) /* patch triangles are in face order */
                    slot_end += t->faces[ps->faces[pr->first_face + ++slot]].tri_count;
                double vtx[9], normal[3];
                triangle_corners_double(m, 0, ps->tris[pr->first_tri + j], vtx);
                area = triangle_normal(vtx, normal) / total;
                if (u < below + area || j + 1 == pr->tri_count)
                    break;
                below += area;
            }
            sample_ref *sample = &out[(size_t)p * samples + k];
            sample->tri = ps->tris[pr->first_tri + j];
            sample->slot = slot;
            double local_u = area > 0 ? fmin(1, fmax(0, (u - below) / area)) : 0.5;
            ff_square_to_triangle(local_u, v, &sample->wa, &sample->wb, &sample->wc);
        }
        sort_by_slot(out + (size_t)p * samples, samples, pr->face_count, count, scratch);
        node_ranges(pr, ps->nodes + pr->first_node, out + (size_t)p * samples, samples,
                    node_samples + 2 * (size_t)pr->first_node);
    }
    free(count);
    free(scratch);
    return true;
}
