/*
 * Point, spot and sun lights and distant sets (docs/ALGORITHM.md §7): sources without area, shot
 * once before any patch into every frame with one hard shadow ray per receiver (per direction of
 * a set).
 */
#include <math.h>
#include <string.h>

#include "geometry.h"
#include "solver.h"

double light_factor(const light *l, uint32_t frame, const double p[3], const double n[3], double sun_distance,
                    double target[3])
{
    uint32_t t = l->desc.transform_per_frame ? frame : 0;
    if (l->desc.type == ANIMRAD_LIGHT_DISTANT_SET) {
        /* Its directions' factors, unweighted: the gather weighs each by its intensity. */
        double sum = 0;
        for (uint32_t k = 0; k < l->desc.direction_count; k++) {
            const float *dir = l->direction + 3 * (size_t)k;
            sum += fmax(0.0, -(n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2]));
        }
        memcpy(target, p, 3 * sizeof *target);
        return sum / ANIMRAD_PI;
    }
    if (l->desc.type == ANIMRAD_LIGHT_SUN) {
        const float *dir = l->direction + 3 * (size_t)t;
        double cos_receiver = -(n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2]);
        for (int a = 0; a < 3; a++)
            target[a] = p[a] - sun_distance * dir[a];
        return cos_receiver > 0 ? cos_receiver / ANIMRAD_PI : 0;
    }
    const float *position = l->position + 3 * (size_t)t;
    double d[3] = {position[0] - p[0], position[1] - p[1], position[2] - p[2]};
    double r2 = dot3(d, d);
    for (int a = 0; a < 3; a++)
        target[a] = position[a];
    if (!(r2 > 0))
        return 0;
    double r = sqrt(r2);
    double cos_receiver = dot3(n, d) / r;
    if (cos_receiver <= 0)
        return 0;
    double spot = 1;
    if (l->desc.type == ANIMRAD_LIGHT_SPOT) {
        /* A spot: its falloff (the cosine to the axis, or none), times a smoothstep over
         * blend * (1 - cos(half angle)) inside the cone edge, as Blender's spot_blend. */
        const float *dir = l->direction + 3 * (size_t)t;
        double x = -(d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2]) / r;
        double edge = cos(0.5 * l->desc.spot_angle);
        if (x <= edge)
            return 0;
        spot = l->desc.spot_falloff == ANIMRAD_SPOT_FALLOFF_COSINE ? x : 1;
        double spread = (1 - edge) * l->desc.spot_blend;
        if (spread > 0 && x - edge < spread) {
            double u = (x - edge) / spread;
            spot *= u * u * (3 - 2 * u);
        }
    }
    return spot * cos_receiver / (ANIMRAD_PI * r2);
}
