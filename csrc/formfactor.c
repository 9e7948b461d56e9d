/*
 * Form factors for ray-traced progressive refinement.
 *
 * Receivers are points (mesh vertices), shooters are polygons, as in Wallace, Elmquist & Haines,
 * "A Ray Tracing Algorithm for Progressive Radiosity" (SIGGRAPH 1989). Their disk approximation
 * A/k cos cos / (pi r^2 + A/k) is badly wrong near the shooter and can exceed 1, so the solver
 * uses the exact point-to-polygon form factor (Lambert's contour integral, as in Baum, Rushmeier &
 * Winget, "Improving Radiosity Solutions Through the Use of Analytically Determined Form-Factors",
 * SIGGRAPH 1989) for the unoccluded value, and the samples only to estimate the visible fraction.
 */
#include "formfactor.h"

#include <math.h>

#define PI 3.14159265358979323846

static inline void sub3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}
static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Keeps the part of a convex polygon (given relative to the receiver) with n.x >= 0: one
 * Sutherland-Hodgman step. A triangle clipped by one plane has at most four vertices. */
static int clip_to_hemisphere(const double (*in)[3], int count, const double n[3], double (*out)[3])
{
    int out_count = 0;
    for (int i = 0; i < count; i++) {
        const double *a = in[i], *b = in[(i + 1) % count];
        double da = dot3(n, a), db = dot3(n, b);
        if (da >= 0) {
            out[out_count][0] = a[0];
            out[out_count][1] = a[1];
            out[out_count][2] = a[2];
            out_count++;
        }
        if ((da >= 0) != (db >= 0)) {
            double t = da / (da - db);
            for (int k = 0; k < 3; k++)
                out[out_count][k] = a[k] + t * (b[k] - a[k]);
            out_count++;
        }
    }
    return out_count;
}

double ff_point_triangle(const double p[3], const double n[3], const double a[3], const double b[3],
                         const double c[3])
{
    double ab[3], ac[3], tri_normal[3], pa[3];
    sub3(b, a, ab);
    sub3(c, a, ac);
    cross3(ab, ac, tri_normal);
    double twice_area = sqrt(dot3(tri_normal, tri_normal));
    if (!(twice_area > 0))
        return 0;
    /* One-sided shooter: the receiver must be strictly in front of the triangle's plane. A
     * receiver in the plane sees it edge-on (0); the relative bound keeps that case exact. */
    sub3(p, a, pa);
    double height = dot3(tri_normal, pa) / twice_area;
    if (!(height > 1e-12 * sqrt(twice_area)))
        return 0;

    double corners[3][3], clipped[4][3];
    sub3(a, p, corners[0]);
    sub3(b, p, corners[1]);
    sub3(c, p, corners[2]);
    int count = clip_to_hemisphere((const double(*)[3])corners, 3, n, clipped);
    if (count < 3)
        return 0;

    /* F = 1/(2 pi) sum over edges of angle(R_i, R_i+1) * n . unit(R_i x R_i+1). */
    double sum = 0;
    for (int i = 0; i < count; i++) {
        const double *r0 = clipped[i], *r1 = clipped[(i + 1) % count];
        double cr[3];
        cross3(r0, r1, cr);
        double cross_length = sqrt(dot3(cr, cr));
        if (!(cross_length > 0))
            continue; /* a collapsed edge (clipping at a vertex) contributes nothing */
        double angle = atan2(cross_length, dot3(r0, r1));
        sum += angle * dot3(n, cr) / cross_length;
    }
    double ff = fabs(sum) / (2 * PI);
    return ff > 1 ? 1 : ff;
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
    return sample_area * along_receiver * along_shooter / (r2 * (PI * r2 + sample_area));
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
