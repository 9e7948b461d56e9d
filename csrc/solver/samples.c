/*
 * Shooter samples (docs/ALGORITHM.md §6): stratified points of every face, fixed in barycentric
 * coordinates from the first frame's triangle areas, so the same points of a face are used in
 * every frame (a moving shooter carries its samples with it). Stored in patch face order, so the
 * faces of a node of a patch's tree (§4a) hold one run of samples, of which the node's rays take
 * an evenly strided subset.
 */
#include <math.h>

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

void samples_build(const topology *t, const patch_set *ps, uint32_t samples, uint32_t seed, sample_ref *out)
{
    for (uint32_t q = 0; q < t->face_count; q++) {
        uint32_t face = ps->faces[q];
        const face_ref *fr = &t->faces[face];
        const mesh *m = &t->scene_meshes[fr->mesh];
        double total = 0;
        for (uint32_t j = 0; j < fr->tri_count; j++) {
            double vtx[9], normal[3];
            triangle_corners_double(m, 0, t->face_tris[fr->first_tri + j], vtx);
            total += triangle_normal(vtx, normal);
        }
        if (fr->tri_count == 0 || !(total > 0))
            continue;
        uint64_t h = splitmix64(((uint64_t)seed << 32) ^ face);
        double shift_u = (double)(h >> 11) * 0x1.0p-53;
        double shift_v = (double)(splitmix64(h) >> 11) * 0x1.0p-53;
        for (uint32_t k = 0; k < samples; k++) {
            double u, v, below = 0, area = 0;
            ff_sample_point(k, samples, shift_u, shift_v, &u, &v);
            uint32_t j = 0;
            for (; j < fr->tri_count; j++) { /* the triangle whose share of the area holds u */
                double vtx[9], normal[3];
                triangle_corners_double(m, 0, t->face_tris[fr->first_tri + j], vtx);
                area = triangle_normal(vtx, normal) / total;
                if (u < below + area || j + 1 == fr->tri_count)
                    break;
                below += area;
            }
            sample_ref *sample = &out[(size_t)q * samples + k];
            sample->tri = t->face_tris[fr->first_tri + j];
            double local_u = area > 0 ? fmin(1, fmax(0, (u - below) / area)) : 0.5;
            ff_square_to_triangle(local_u, v, &sample->wa, &sample->wb, &sample->wc);
        }
    }
}

void midpoint_points(const double v[9], int split, double (*points)[3])
{
    uint32_t count = 0;
    for (int a = 0; a < split; a++)
        for (int b = 0; a + b < split; b++)
            for (int up = 0; up < (a + b + 1 < split ? 2 : 1); up++) {
                double wa = (a + (up ? 2.0 : 1.0) / 3) / split, wb = (b + (up ? 2.0 : 1.0) / 3) / split;
                for (int k = 0; k < 3; k++)
                    points[count][k] = (1 - wa - wb) * v[k] + wa * v[3 + k] + wb * v[6 + k];
                count++;
            }
}
