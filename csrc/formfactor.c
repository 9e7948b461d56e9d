/*
 * Form factors for ray-traced progressive refinement.
 *
 * Receivers are points (mesh vertices), shooters are polygons, as in Wallace, Elmquist & Haines,
 * "A Ray Tracing Algorithm for Progressive Radiosity" (SIGGRAPH 1989). Their disk approximation
 * A/k cos cos / (pi r^2 + A/k) is badly wrong near the shooter and can exceed 1, so the solver
 * uses the exact point-to-polygon form factor (Lambert's contour integral, as in Baum, Rushmeier &
 * Winget, "Improving Radiosity Solutions Through the Use of Analytically Determined Form-Factors",
 * SIGGRAPH 1989) for the unoccluded value, and the samples only to estimate the visible fraction
 * (docs/ALGORITHM.md §6).
 */
#include "formfactor.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

#include "constants.h"
#include "geometry.h"

/* Keeps the part of a polygon (given relative to the receiver) with n.x >= 0: one
 * Sutherland-Hodgman step. A concave polygon may come out with pairs of opposite edges along the
 * cut; their contour terms cancel. out has room for 2 * count vertices. */
static uint32_t clip_to_hemisphere(const double *in, uint32_t count, const double n[3], double *out)
{
    uint32_t out_count = 0;
    for (uint32_t i = 0; i < count; i++) {
        const double *a = in + 3 * i, *b = in + 3 * ((i + 1) % count);
        double da = dot3(n, a), db = dot3(n, b);
        if (da >= 0) {
            for (int k = 0; k < 3; k++)
                out[3 * out_count + k] = a[k];
            out_count++;
        }
        if ((da >= 0) != (db >= 0)) {
            double t = da / (da - db);
            for (int k = 0; k < 3; k++)
                out[3 * out_count + k] = a[k] + t * (b[k] - a[k]);
            out_count++;
        }
    }
    return out_count;
}

/* Lambert's contour sum over one closed loop of points relative to the receiver:
 * sum over edges of angle(R_i, R_i+1) * n . unit(R_i x R_i+1). */
static double contour_sum(const double *points, uint32_t count, const double n[3])
{
    double sum = 0;
    for (uint32_t i = 0; i < count; i++) {
        const double *r0 = points + 3 * i, *r1 = points + 3 * ((i + 1) % count);
        double cr[3];
        cross3(r0, r1, cr);
        double cross_length = sqrt(dot3(cr, cr));
        if (!(cross_length > 0))
            continue; /* a collapsed edge (clipping at a vertex) contributes nothing */
        double angle = atan2(cross_length, dot3(r0, r1));
        sum += angle * dot3(n, cr) / cross_length;
    }
    return sum;
}

double ff_point_polygon(const double p[3], const double n[3], const double *points, const uint32_t *loop_sizes,
                        uint32_t loop_count, const double plane_normal[3], double size, double *scratch)
{
    if (loop_count == 0) /* a patch without a boundary (every triangle degenerate) has no point to read */
        return 0;
    /* One-sided shooter: the receiver must be strictly in front of the polygon's plane. A
     * receiver in the plane sees it edge-on (0). The positions are floats, so a receiver on the
     * polygon itself (a corner of one of its faces, facing its way) lies off its plane by their
     * rounding: counted as in the plane, where it sees next to nothing. Read from there, just off
     * a bent outline and next to its vertex, the contour sum could be anything up to 1. A
     * receiver across the plane's normal (a floor's corner at a wall) keeps the tight test. */
    double pa[3];
    sub3(p, points, pa);
    double in_plane = 1e-12 * size;
    if (dot3(n, plane_normal) > 0)
        in_plane += 16 * FLT_EPSILON * fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
    if (!(dot3(plane_normal, pa) > in_plane))
        return 0;
    double sum = 0;
    const double *loop = points;
    for (uint32_t l = 0; l < loop_count; l++) {
        uint32_t count = loop_sizes[l];
        double *relative = scratch, *clipped = scratch + 3 * (size_t)count;
        for (uint32_t i = 0; i < count; i++)
            sub3(loop + 3 * i, p, relative + 3 * i);
        uint32_t kept = clip_to_hemisphere(relative, count, n, clipped);
        if (kept >= 3)
            sum += contour_sum(clipped, kept, n);
        loop += 3 * (size_t)count;
    }
    double ff = fabs(sum) / (2 * ANIMRAD_PI);
    return ff > 1 ? 1 : ff;
}

double ff_point_triangle(const double p[3], const double n[3], const double a[3], const double b[3],
                         const double c[3])
{
    double points[9], ab[3], ac[3], normal[3], scratch[3 * 3 * 3];
    for (int k = 0; k < 3; k++) {
        points[k] = a[k];
        points[3 + k] = b[k];
        points[6 + k] = c[k];
    }
    sub3(b, a, ab);
    sub3(c, a, ac);
    cross3(ab, ac, normal);
    double twice_area = sqrt(dot3(normal, normal));
    if (!(twice_area > 0))
        return 0;
    for (int k = 0; k < 3; k++)
        normal[k] /= twice_area;
    const uint32_t loop_size = 3;
    return ff_point_polygon(p, n, points, &loop_size, 1, normal, sqrt(twice_area), scratch);
}

double ff_disk_sample(const double p[3], const double n[3], const double x[3], const double ns[3],
                      double sample_area)
{
    double d[3];
    sub3(x, p, d);
    double r2 = dot3(d, d);
    /* cos(theta_receiver) cos(theta_shooter) = (n.d)(-ns.d) / r^2, without a square root. */
    double along_receiver = dot3(n, d), along_shooter = -dot3(ns, d);
    if (!(r2 > 0) || along_receiver <= 0 || along_shooter <= 0)
        return 0;
    return sample_area * along_receiver * along_shooter / (r2 * (ANIMRAD_PI * r2 + sample_area));
}

/* Van der Corput radical inverse in base 2. */
static double radical_inverse2(uint32_t bits)
{
    bits = (bits << 16) | (bits >> 16);
    bits = ((bits & 0x55555555u) << 1) | ((bits & 0xAAAAAAAAu) >> 1);
    bits = ((bits & 0x33333333u) << 2) | ((bits & 0xCCCCCCCCu) >> 2);
    bits = ((bits & 0x0F0F0F0Fu) << 4) | ((bits & 0xF0F0F0F0u) >> 4);
    bits = ((bits & 0x00FF00FFu) << 8) | ((bits & 0xFF00FF00u) >> 8);
    return (double)bits * (1.0 / 4294967296.0);
}

void ff_sample_point(uint32_t k, uint32_t count, double shift_u, double shift_v, double *u, double *v)
{
    double su = ((double)k + 0.5) / (double)count + shift_u;
    double sv = radical_inverse2(k) + shift_v;
    *u = su - floor(su);
    *v = sv - floor(sv);
}

void ff_square_to_triangle(double u, double v, double *wa, double *wb, double *wc)
{
    double s = sqrt(u);
    *wa = 1 - s;
    *wb = s * (1 - v);
    *wc = s * v;
}
