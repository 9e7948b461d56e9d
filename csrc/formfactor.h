/* Form factors from a receiver point to a shooting polygon (formfactor.c). */
#ifndef ANIMRAD_FORMFACTOR_H
#define ANIMRAD_FORMFACTOR_H

#include <stdint.h>

/* Exact unoccluded form factor from a differential receiver at p with unit normal n to the
 * triangle (a, b, c), which emits on the side of its geometric normal (b-a) x (c-a) only.
 * The part of the triangle behind the receiver's tangent plane is clipped away first, so the
 * value is the projected solid angle / pi of what the receiver can see: in [0, 1]. It is 0 when
 * p is on or behind the triangle's plane, or, facing the triangle's way (n . normal > 0), closer
 * to it than the float rounding of p's coordinates (16 FLT_EPSILON times the largest). Lambert's
 * contour integral (Baum et al. 1989). */
double ff_point_triangle(const double p[3], const double n[3], const double a[3], const double b[3],
                         const double c[3]);

/* Exact unoccluded form factor from a receiver at p (unit normal n) to a planar polygon with holes:
 * loop_count closed loops of loop_sizes[l] points each, stored one after the other in points (3
 * doubles per point), outer loops counter-clockwise and holes clockwise seen from the front, the
 * side plane_normal (unit) points to. Clipped to the receiver's hemisphere, and in the plane, as
 * above. size is the polygon's length scale, for the in-plane test. scratch holds 9 * (largest loop size) doubles.
 * No loop (loop_count 0): 0, and points is not read. */
double ff_point_polygon(const double p[3], const double n[3], const double *points, const uint32_t *loop_sizes,
                        uint32_t loop_count, const double plane_normal[3], double size, double *scratch);

/* The disk approximation of one sample of a shooter (Wallace, Elmquist & Haines 1989): a receiver at
 * p with normal n, a sample at x with normal ns standing for sample_area. Kept for comparison in
 * tests and benchmarks; the solver uses it only as a visibility weight. */
double ff_disk_sample(const double p[3], const double n[3], const double x[3], const double ns[3],
                      double sample_area);

/* The k-th of count stratified points in the unit square, rotated by (shift_u, shift_v) in [0,1):
 * a Hammersley set with a Cranley-Patterson rotation, identical for a given seed. */
void ff_sample_point(uint32_t k, uint32_t count, double shift_u, double shift_v, double *u, double *v);

/* Maps (u, v) in the unit square to barycentric weights (wa, wb, wc) uniform over a triangle. */
void ff_square_to_triangle(double u, double v, double *wa, double *wb, double *wc);

#endif
