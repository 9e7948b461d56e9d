/* The exact point-to-polygon form factor against closed-form values, and its bounds near edges. */
#include <math.h>

#include "formfactor.h"
#include "test_util.h"

#define PI 3.14159265358979323846

/* Form factor from point p (normal n) to the axis-aligned rectangle [x0,x1]x[y0,y1] at height z
 * facing down (-z), as two triangles. */
static double to_rectangle(const double p[3], const double n[3], double x0, double x1, double y0, double y1, double z)
{
    double a[3] = {x0, y0, z}, b[3] = {x1, y0, z}, c[3] = {x1, y1, z}, d[3] = {x0, y1, z};
    /* Counter-clockwise seen from below: the normal points down. */
    return ff_point_triangle(p, n, a, c, b) + ff_point_triangle(p, n, a, d, c);
}

static void test_coaxial_disk(void)
{
    const double radius = 0.7, height = 0.4;
    const int segments = 4096;
    double p[3] = {0, 0, 0}, n[3] = {0, 0, 1}, centre[3] = {0, 0, height};
    double sum = 0;
    for (int i = 0; i < segments; i++) {
        double t0 = 2 * PI * i / segments, t1 = 2 * PI * (i + 1) / segments;
        double a[3] = {radius * cos(t0), radius * sin(t0), height}, b[3] = {radius * cos(t1), radius * sin(t1), height};
        sum += ff_point_triangle(p, n, centre, b, a); /* clockwise from above: faces down */
    }
    /* The inscribed polygon's area is short of the disk's by about (2 pi^2 / 3) / segments^2. */
    CHECK_NEAR(sum, radius * radius / (radius * radius + height * height), 1e-6);
}

static void test_unit_square_at_height_one(void)
{
    double p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
    CHECK_NEAR(to_rectangle(p, n, -0.5, 0.5, -0.5, 0.5, 1), 0.239456, 1e-6);
    /* A corner under the square's corner: a quarter of the 2x2 square centred above. */
    CHECK_NEAR(to_rectangle(p, n, 0, 1, 0, 1, 1), 0.25 * to_rectangle(p, n, -1, 1, -1, 1, 1), 1e-12);
}

/* Average over a receiver square (midpoint rule on a grid) of the point form factor. */
static double patch_average(int grid, void (*point_at)(double u, double v, double p[3], double n[3]),
                            double (*to_shooter)(const double p[3], const double n[3]))
{
    double sum = 0;
    for (int j = 0; j < grid; j++)
        for (int i = 0; i < grid; i++) {
            double p[3], n[3];
            point_at((i + 0.5) / grid, (j + 0.5) / grid, p, n);
            sum += to_shooter(p, n);
        }
    return sum / ((double)grid * grid);
}

static void floor_point(double u, double v, double p[3], double n[3])
{
    p[0] = u, p[1] = v, p[2] = 0;
    n[0] = 0, n[1] = 0, n[2] = 1;
}
static double to_ceiling_square(const double p[3], const double n[3])
{
    return to_rectangle(p, n, 0, 1, 0, 1, 1);
}
/* The wall x = 0, y in [0,1], z in [0,1], facing +x. */
static double to_wall_square(const double p[3], const double n[3])
{
    double a[3] = {0, 0, 0}, b[3] = {0, 1, 0}, c[3] = {0, 1, 1}, d[3] = {0, 0, 1};
    return ff_point_triangle(p, n, a, b, c) + ff_point_triangle(p, n, a, c, d);
}

static void test_patch_to_patch(void)
{
    /* Parallel unit squares one apart (Howell's catalogue C-11, X = Y = 1): 0.19982. */
    CHECK_NEAR(patch_average(200, floor_point, to_ceiling_square), 0.19982, 2e-5);
    /* Perpendicular unit squares sharing an edge (C-14, W = H = 1): 0.20004. */
    CHECK_NEAR(patch_average(400, floor_point, to_wall_square), 0.20004, 2e-4);
}

static void test_near_edge_bounded(void)
{
    /* A floor point approaching the wall's bottom edge sees the wall fill half its hemisphere. */
    double previous = 0;
    const double distances[] = {1e-1, 1e-2, 1e-3, 1e-6, 1e-9};
    for (int i = 0; i < 5; i++) {
        double p[3] = {distances[i], 0.5, 0}, n[3] = {0, 0, 1};
        double f = to_wall_square(p, n);
        CHECK(isfinite(f));
        CHECK(f <= 0.5 + 1e-12);
        CHECK(f > previous); /* grows monotonically towards the edge */
        previous = f;
    }
    CHECK_NEAR(previous, 0.5, 1e-6);
    /* On the edge itself the wall is seen edge-on. */
    double on_edge[3] = {0, 0.5, 0}, n[3] = {0, 0, 1};
    CHECK(to_wall_square(on_edge, n) == 0);
    /* The disk approximation with 4x4 samples is far off near the edge (why the solver does not use it). */
    double p[3] = {0.1, 0.5, 0}, disk = 0;
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++) {
            double x[3] = {0, (i + 0.5) / 4, (j + 0.5) / 4}, ns[3] = {1, 0, 0};
            disk += ff_disk_sample(p, n, x, ns, 1.0 / 16);
        }
    double exact = to_wall_square(p, n);
    printf("near edge at 0.1: exact %.5f, disk approximation 4x4 %.5f (%+.1f%%)\n", exact, disk,
           100 * (disk / exact - 1));
    CHECK(fabs(disk / exact - 1) > 0.1);
}

static void test_grazing_and_back_faces(void)
{
    double n[3] = {0, 0, 1};
    /* Receiver in the shooter's plane (beside it): exactly 0. */
    double beside[3] = {2, 0.5, 1};
    CHECK(to_rectangle(beside, n, 0, 1, 0, 1, 1) == 0);
    /* Shooter behind the receiver's tangent plane. */
    double above[3] = {0.5, 0.5, 2};
    CHECK(to_rectangle(above, n, 0, 1, 0, 1, 1) == 0);
    /* Receiver behind a one-sided shooter: the square faces down, the receiver looks down at it. */
    double down[3] = {0, 0, -1};
    CHECK(to_rectangle(above, down, 0, 1, 0, 1, 1) == 0);
    /* A shooter half behind the receiver's plane is clipped: half of the symmetric value. */
    double wall_normal[3] = {1, 0, 0}, on_axis[3] = {0, 0, 0};
    double full = to_rectangle(on_axis, (double[3]){0, 0, 1}, -1, 1, -1, 1, 1);
    double tilted = to_rectangle(on_axis, wall_normal, -1, 1, -1, 1, 1);
    CHECK(tilted > 0 && tilted < full);
}

static void test_closed_cube_sums_to_one(void)
{
    /* From any interior point, the six inward faces of a cube fill the hemisphere exactly. */
    double corners[8][3];
    for (int i = 0; i < 8; i++)
        for (int a = 0; a < 3; a++)
            corners[i][a] = (i >> a) & 1;
    /* Each face: four corner indices counter-clockwise seen from inside. */
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    const double points[3][3] = {{0.5, 0.5, 1e-9}, {0.01, 0.02, 1e-9}, {0.3, 0.9, 0.4}};
    const double normals[3][3] = {{0, 0, 1}, {0, 0, 1}, {0.48, -0.6, 0.64}};
    for (int k = 0; k < 3; k++) {
        double sum = 0;
        for (int f = 0; f < 6; f++) {
            const double *a = corners[faces[f][0]], *b = corners[faces[f][1]], *c = corners[faces[f][2]],
                         *d = corners[faces[f][3]];
            sum += ff_point_triangle(points[k], normals[k], a, b, c) + ff_point_triangle(points[k], normals[k], a, c, d);
        }
        CHECK_NEAR(sum, 1.0, 1e-9);
    }
}

static void test_samples_stratified(void)
{
    /* Every one of 16 strata of the unit square's first axis holds exactly one of 16 samples. */
    int strata[16] = {0};
    for (uint32_t k = 0; k < 16; k++) {
        double u, v;
        ff_sample_point(k, 16, 0.37, 0.81, &u, &v);
        CHECK(u >= 0 && u < 1 && v >= 0 && v < 1);
        strata[(int)(u * 16)]++;
    }
    for (int i = 0; i < 16; i++)
        CHECK(strata[i] == 1);
    double wa, wb, wc;
    ff_square_to_triangle(0.3, 0.6, &wa, &wb, &wc);
    CHECK_NEAR(wa + wb + wc, 1, 1e-15);
    CHECK(wa >= 0 && wb >= 0 && wc >= 0);
}

/* A receiver on a face of the shooter itself, facing its way, sees none of it: the corners of a
 * flat-shaded tilted quad (a UV sphere's, 15 degrees a side, at 1,000 positions), each inset
 * towards its triangles' centroid as a receiver is (RECEIVER_INSET), read the quad's outline.
 * Their float coordinates leave them off its plane by rounding, and the contour sum read from
 * there, next to a vertex, gave up to 1. */
static void test_receiver_on_its_own_face(void)
{
    double worst = 0;
    for (int k = 0; k < 1000; k++) {
        double theta = 0.1 + 2.9 * (k % 40) / 40.0, phi = 0.37 * k, step = PI / 12;
        double loop[12], scratch[9 * 4];
        for (int c = 0; c < 4; c++) {
            double t = theta + (c == 1 || c == 2 ? step : 0), f = phi + (c >= 2 ? step : 0);
            double x[3] = {0.3 + 0.7 * sin(t) * cos(f), 0.2 + 0.7 * sin(t) * sin(f), 1.0 + 0.7 * cos(t)};
            for (int a = 0; a < 3; a++)
                loop[3 * c + a] = (float)x[a];
        }
        /* Outward normal of the two triangles (0, 1, 2) and (0, 2, 3), area-weighted. */
        double e1[3], e2[3], e3[3], n1[3], n2[3], normal[3];
        for (int a = 0; a < 3; a++) {
            e1[a] = loop[3 + a] - loop[a];
            e2[a] = loop[6 + a] - loop[a];
            e3[a] = loop[9 + a] - loop[a];
        }
        n1[0] = e1[1] * e2[2] - e1[2] * e2[1], n1[1] = e1[2] * e2[0] - e1[0] * e2[2], n1[2] = e1[0] * e2[1] - e1[1] * e2[0];
        n2[0] = e2[1] * e3[2] - e2[2] * e3[1], n2[1] = e2[2] * e3[0] - e2[0] * e3[2], n2[2] = e2[0] * e3[1] - e2[1] * e3[0];
        for (int a = 0; a < 3; a++)
            normal[a] = n1[a] + n2[a];
        double length = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
        if (normal[0] * loop[0] + normal[1] * loop[1] + normal[2] * loop[2] - (0.3 * normal[0] + 0.2 * normal[1] + normal[2]) < 0)
            length = -length; /* the loop winds inwards: reverse the normal so it faces out */
        for (int a = 0; a < 3; a++)
            normal[a] /= length;
        if (length < 0) {
            for (int a = 0; a < 3; a++) { /* and the loop, counter-clockwise from the front */
                double swap = loop[3 + a];
                loop[3 + a] = loop[9 + a];
                loop[9 + a] = swap;
            }
        }
        float corner_normal[3] = {(float)normal[0], (float)normal[1], (float)normal[2]};
        double n[3] = {corner_normal[0], corner_normal[1], corner_normal[2]}, centroid[3] = {0, 0, 0};
        for (int c = 0; c < 4; c++)
            for (int a = 0; a < 3; a++)
                centroid[a] += loop[3 * c + a] / 4;
        const uint32_t size = 4;
        for (int c = 0; c < 4; c++) {
            double p[3];
            for (int a = 0; a < 3; a++)
                p[a] = loop[3 * c + a] + 1e-4 * (centroid[a] - loop[3 * c + a]);
            double f = ff_point_polygon(p, n, loop, &size, 1, normal, 0.18, scratch);
            worst = fmax(worst, f);
        }
    }
    printf("receiver on its own face: largest form factor to it %.3g\n", worst);
    CHECK(worst < 1e-6);
}

int main(void)
{
    test_coaxial_disk();
    test_unit_square_at_height_one();
    test_patch_to_patch();
    test_near_edge_bounded();
    test_grazing_and_back_faces();
    test_closed_cube_sums_to_one();
    test_receiver_on_its_own_face();
    test_samples_stratified();
    return test_finish("test_formfactor");
}
