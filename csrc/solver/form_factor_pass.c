/*
 * Pass 1 of a shot (docs/ALGORITHM.md §6, §7): the unoccluded form factor from every receiver to
 * the shooter in every active frame, exact for a patch's outline (Baum et al. 1989) or a curved
 * cluster's triangles. A static receiver and a static shooter share one value for all frames.
 */
#include <omp.h>

#include "formfactor.h"
#include "geometry.h"
#include "solver.h"

double face_factor(const topology *t, uint32_t face, uint32_t geo, const double p[3], const double n[3])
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

/* A curved cluster's faces do not hide one another from most points (they face about the same
 * way); where they do, the rays see it (§10a). */
double patch_factor(const topology *t, const patch_set *ps, const patch_ref *pr, const shooter_frame *sf,
                    const double p[3], const double n[3], double *scratch)
{
    if (!pr->curved)
        return ff_point_polygon(p, n, sf->loop_points, ps->loop_sizes + pr->first_loop, pr->loop_count,
                                sf->plane_normal, sf->size, scratch);
    double sum = 0;
    for (uint32_t q = 0; q < pr->face_count; q++)
        sum += face_factor(t, ps->faces[pr->first_face + q], sf->geo, p, n);
    return sum > 1 ? 1 : sum;
}

void form_factor_pass(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, thread_state *ts,
                      uint32_t threads)
{
    uint32_t n = sh->active_count;
    const patch_ref *shooter = sh->patch != UINT32_MAX ? &ps->patches[sh->patch] : NULL;
    uint32_t count = share_receiver_count(sh->share, t);
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads) if (count >= PARALLEL_MINIMUM)
    for (uint32_t i = 0; i < count; i++) {
        uint32_t r = share_receiver(sh->share, i);
        thread_state *own = &ts[omp_get_thread_num()];
        const mesh *m = &t->scene_meshes[t->receivers[r].mesh];
        double *unoccluded = b->unoccluded + receiver_row(sh->share, r) * n;
        bool once = t->receiver_static[r] && sh->shooter_static;
        for (uint32_t j = 0; j < n; j++) {
            uint32_t frame = sh->active_frames[j];
            if (once && j > 0) {
                unoccluded[j] = unoccluded[0];
                continue;
            }
            if (!mesh_present(m, frame)) {
                unoccluded[j] = 0;
                continue;
            }
            size_t slot = receiver_slot(t, r, frame);
            const double *p = t->receiver_point + 3 * slot, *normal = t->receiver_normal + 3 * slot;
            double factor = 0;
            if (shooter) {
                const shooter_frame *sf = &b->shooter[sh->shooter_static ? 0 : j];
                factor = patch_factor(t, ps, shooter, sf, p, normal, own->polygon_scratch);
            } else {
                double target[3];
                factor = light_factor(sh->light, frame, p, normal, t->sun_distance, target);
            }
            unoccluded[j] = factor;
            own->form_factors++;
        }
    }
}
