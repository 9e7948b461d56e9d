#include "test_util.h"

#include <math.h>
#include <string.h>

#define ANIMRAD_TEST_PI 3.14159265358979323846

int test_failures = 0;

int test_finish(const char *name)
{
    if (test_failures == 0) {
        printf("%s: all checks passed\n", name);
        return 0;
    }
    printf("%s: %d checks failed\n", name, test_failures);
    return 1;
}

static void *grow(void *array, size_t count, size_t element_size)
{
    void *grown = realloc(array, count * element_size);
    if (!grown) {
        fprintf(stderr, "test_util: out of memory\n");
        exit(2);
    }
    return grown;
}

/* Room for quads more faces: 4 corners, 2 triangles and 1 face each. */
static void reserve_quads(test_mesh *mesh, uint32_t quads)
{
    mesh->corner_normals = grow(mesh->corner_normals, (size_t)(mesh->corner_count + 4 * quads) * 3, sizeof(float));
    mesh->triangle_vertices = grow(mesh->triangle_vertices, (size_t)(mesh->triangle_count + 2 * quads) * 3, sizeof(uint32_t));
    mesh->triangle_corners = grow(mesh->triangle_corners, (size_t)(mesh->triangle_count + 2 * quads) * 3, sizeof(uint32_t));
    mesh->triangle_faces = grow(mesh->triangle_faces, (size_t)(mesh->triangle_count + 2 * quads), sizeof(uint32_t));
    mesh->reflectance = grow(mesh->reflectance, (size_t)(mesh->face_count + quads) * 3, sizeof(float));
    mesh->emission = grow(mesh->emission, (size_t)(mesh->face_count + quads) * 3, sizeof(float));
}

/* One reserved quad face over vertices v (two triangles), its four corners of unit normal normal. */
static void add_quad(test_mesh *mesh, const uint32_t v[4], const double normal[3], float reflectance, float emission)
{
    uint32_t c = mesh->corner_count, f = mesh->face_count, t = mesh->triangle_count;
    for (int k = 0; k < 4; k++)
        for (int a = 0; a < 3; a++)
            mesh->corner_normals[3 * (size_t)(c + k) + a] = (float)normal[a];
    const uint32_t tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (int s = 0; s < 2; s++) {
        for (int k = 0; k < 3; k++) {
            mesh->triangle_vertices[3 * (size_t)(t + s) + k] = v[tri[s][k]];
            mesh->triangle_corners[3 * (size_t)(t + s) + k] = c + tri[s][k];
        }
        mesh->triangle_faces[t + s] = f;
    }
    for (int a = 0; a < 3; a++) {
        mesh->reflectance[3 * (size_t)f + a] = reflectance;
        mesh->emission[3 * (size_t)f + a] = emission;
    }
    mesh->corner_count += 4;
    mesh->triangle_count += 2;
    mesh->face_count += 1;
}

void test_mesh_add_grid(test_mesh *mesh, const double origin[3], const double edge_u[3],
                        const double edge_v[3], uint32_t n, float reflectance, float emission)
{
    double normal[3] = {edge_u[1] * edge_v[2] - edge_u[2] * edge_v[1],
                        edge_u[2] * edge_v[0] - edge_u[0] * edge_v[2],
                        edge_u[0] * edge_v[1] - edge_u[1] * edge_v[0]};
    double length = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    uint32_t first_vertex = mesh->vertex_count;
    uint32_t side = n + 1;

    mesh->positions = grow(mesh->positions, (size_t)(mesh->vertex_count + side * side) * 3, sizeof(float));
    for (uint32_t j = 0; j < side; j++) {
        for (uint32_t i = 0; i < side; i++) {
            float *p = mesh->positions + 3 * (size_t)mesh->vertex_count++;
            for (int k = 0; k < 3; k++)
                p[k] = (float)(origin[k] + edge_u[k] * i / n + edge_v[k] * j / n);
        }
    }
    reserve_quads(mesh, n * n);
    for (uint32_t k = 0; k < 3; k++)
        normal[k] /= length;
    for (uint32_t j = 0; j < n; j++) {
        for (uint32_t i = 0; i < n; i++) {
            uint32_t v[4] = {first_vertex + j * side + i, first_vertex + j * side + i + 1,
                             first_vertex + (j + 1) * side + i + 1, first_vertex + (j + 1) * side + i};
            add_quad(mesh, v, normal, reflectance, emission);
        }
    }
}

void test_mesh_add_torus(test_mesh *mesh, const double center[3], double major, double minor, uint32_t segments,
                         uint32_t rings, float reflectance, float emission)
{
    uint32_t first_vertex = mesh->vertex_count, quads = segments * rings;
    mesh->positions = grow(mesh->positions, (size_t)(mesh->vertex_count + quads) * 3, sizeof(float));
    for (uint32_t i = 0; i < segments; i++) {
        for (uint32_t j = 0; j < rings; j++) {
            double u = 2 * ANIMRAD_TEST_PI * i / segments, v = 2 * ANIMRAD_TEST_PI * j / rings, reach = major + minor * cos(v);
            float *p = mesh->positions + 3 * (size_t)mesh->vertex_count++;
            p[0] = (float)(center[0] + reach * cos(u));
            p[1] = (float)(center[1] + reach * sin(u));
            p[2] = (float)(center[2] + minor * sin(v));
        }
    }
    reserve_quads(mesh, quads);
    for (uint32_t i = 0; i < segments; i++) {
        for (uint32_t j = 0; j < rings; j++) {
            uint32_t i1 = (i + 1) % segments, j1 = (j + 1) % rings;
            uint32_t v[4] = {first_vertex + i * rings + j, first_vertex + i1 * rings + j,
                             first_vertex + i1 * rings + j1, first_vertex + i * rings + j1};
            /* Flat shaded: every corner takes the quad's normal, its diagonals' cross product. */
            const float *a = mesh->positions + 3 * (size_t)v[0], *b = mesh->positions + 3 * (size_t)v[1];
            const float *c = mesh->positions + 3 * (size_t)v[2], *d = mesh->positions + 3 * (size_t)v[3];
            double d1[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, d2[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
            double normal[3] = {d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]};
            double length = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
            for (int e = 0; e < 3; e++)
                normal[e] /= length;
            add_quad(mesh, v, normal, reflectance, emission);
        }
    }
}

/* The six walls of the box [lo, hi]: origin, edge_u, edge_v with edge_u x edge_v pointing out of the
 * box; swapping the edges turns a wall inwards. */
static void add_box_walls(test_mesh *mesh, const double lo[3], const double hi[3], uint32_t n,
                          float reflectance, float emission, int inward)
{
    double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    const double walls[6][3][3] = {
        {{lo[0], lo[1], lo[2]}, {0, dy, 0}, {dx, 0, 0}},  /* floor z = lo, outward -z */
        {{lo[0], lo[1], hi[2]}, {dx, 0, 0}, {0, dy, 0}},  /* ceiling, outward +z */
        {{lo[0], lo[1], lo[2]}, {dx, 0, 0}, {0, 0, dz}},  /* y = lo, outward -y */
        {{lo[0], hi[1], lo[2]}, {0, 0, dz}, {dx, 0, 0}},  /* y = hi, outward +y */
        {{lo[0], lo[1], lo[2]}, {0, 0, dz}, {0, dy, 0}},  /* x = lo, outward -x */
        {{hi[0], lo[1], lo[2]}, {0, dy, 0}, {0, 0, dz}},  /* x = hi, outward +x */
    };
    for (int w = 0; w < 6; w++) {
        const double *edge_u = inward ? walls[w][2] : walls[w][1];
        const double *edge_v = inward ? walls[w][1] : walls[w][2];
        test_mesh_add_grid(mesh, walls[w][0], edge_u, edge_v, n, reflectance, emission);
    }
}

void test_mesh_add_box(test_mesh *mesh, const double lo[3], const double hi[3], uint32_t n,
                       float reflectance, float emission)
{
    add_box_walls(mesh, lo, hi, n, reflectance, emission, 1);
}

void test_mesh_add_solid_box(test_mesh *mesh, const double lo[3], const double hi[3], uint32_t n,
                             float reflectance, float emission)
{
    add_box_walls(mesh, lo, hi, n, reflectance, emission, 0);
}

animrad_mesh_desc test_mesh_desc(const test_mesh *mesh, const char *name)
{
    animrad_mesh_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.name = name;
    desc.vertex_count = mesh->vertex_count;
    desc.triangle_count = mesh->triangle_count;
    desc.corner_count = mesh->corner_count;
    desc.face_count = mesh->face_count;
    desc.triangle_vertices = mesh->triangle_vertices;
    desc.triangle_corners = mesh->triangle_corners;
    desc.triangle_faces = mesh->triangle_faces;
    desc.positions = mesh->positions;
    desc.corner_normals = mesh->corner_normals;
    desc.reflectance = mesh->reflectance;
    desc.emission = mesh->emission;
    return desc;
}

void test_mesh_free(test_mesh *mesh)
{
    free(mesh->positions);
    free(mesh->corner_normals);
    free(mesh->triangle_vertices);
    free(mesh->triangle_corners);
    free(mesh->triangle_faces);
    free(mesh->reflectance);
    free(mesh->emission);
    memset(mesh, 0, sizeof *mesh);
}

uint32_t *test_mesh_corner_vertices(const test_mesh *mesh)
{
    uint32_t *corner_vertex = grow(NULL, mesh->corner_count ? mesh->corner_count : 1, sizeof(uint32_t));
    for (size_t k = 0; k < 3 * (size_t)mesh->triangle_count; k++)
        corner_vertex[mesh->triangle_corners[k]] = mesh->triangle_vertices[k];
    return corner_vertex;
}

float *test_frames_repeated(const float *values, size_t count, uint32_t frames)
{
    float *repeated = grow(NULL, count * frames, sizeof(float));
    for (uint32_t f = 0; f < frames; f++)
        memcpy(repeated + count * f, values, count * sizeof(float));
    return repeated;
}

float *test_frames_translated(const float *xyz, uint32_t point_count, uint32_t frames,
                              const double (*offsets)[3])
{
    size_t count = 3 * (size_t)point_count;
    float *moved = test_frames_repeated(xyz, count, frames);
    for (uint32_t f = 0; f < frames; f++)
        for (size_t k = 0; k < count; k++)
            moved[count * f + k] = (float)(xyz[k] + offsets[f][k % 3]);
    return moved;
}

animrad_scene *test_scene_create(uint32_t frame_count)
{
    animrad_scene *scene = NULL;
    animrad_result result = animrad_scene_create(frame_count, &scene);
    if (result != ANIMRAD_OK || !scene) {
        fprintf(stderr, "animrad_scene_create(%u) returned %s\n", frame_count, animrad_result_string(result));
        exit(2); /* nothing below can run without a scene */
    }
    return scene;
}

uint32_t test_add_mesh(animrad_scene *scene, const animrad_mesh_desc *desc)
{
    uint32_t index = UINT32_MAX;
    animrad_result result = animrad_scene_add_mesh(scene, desc, &index);
    if (result != ANIMRAD_OK) {
        fprintf(stderr, "add_mesh(%s) returned %s: %s\n", desc->name ? desc->name : "NULL",
                animrad_result_string(result), animrad_scene_last_error(scene));
        test_failures++;
        return UINT32_MAX;
    }
    return index;
}

void test_solve_experimental(animrad_scene *scene, const animrad_options *options,
                             const animrad_experimental_options *experimental)
{
    animrad_result result = animrad_solve_experimental(scene, options, experimental);
    if (result != ANIMRAD_OK) {
        fprintf(stderr, "animrad_solve returned %s: %s\n", animrad_result_string(result),
                animrad_scene_last_error(scene));
        test_failures++;
    }
}

void test_solve(animrad_scene *scene, const animrad_options *options)
{
    test_solve_experimental(scene, options, NULL);
}

void test_solve_whole_faces(animrad_scene *scene, const animrad_options *options)
{
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.whole_faces = 1;
    test_solve_experimental(scene, options, &experimental);
}

void test_solve_sequence(animrad_scene *scene, const animrad_options *options, const uint64_t *sequence,
                         size_t length)
{
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.shooter_sequence = sequence;
    experimental.shooter_sequence_length = length;
    experimental.whole_faces = 1;
    test_solve_experimental(scene, options, &experimental);
}

/* A mesh's corner values read by get (radiance or incoming light), named in a failure's message. */
static float *corner_values(animrad_scene *scene, uint32_t mesh_index, uint32_t frame, size_t *out_count,
                            animrad_result (*get)(animrad_scene *, uint32_t, uint32_t, float *, size_t),
                            const char *name)
{
    animrad_mesh_desc desc;
    size_t count = 0;
    if (animrad_scene_get_mesh(scene, mesh_index, &desc) == ANIMRAD_OK)
        count = 3 * (size_t)desc.corner_count;
    float *rgb = grow(NULL, count ? count : 1, sizeof(float));
    memset(rgb, 0, (count ? count : 1) * sizeof(float));
    animrad_result result = get(scene, mesh_index, frame, rgb, count);
    if (result != ANIMRAD_OK) {
        fprintf(stderr, "%s(mesh %u, frame %u) returned %s: %s\n", name, mesh_index, frame,
                animrad_result_string(result), animrad_scene_last_error(scene));
        test_failures++;
    }
    if (out_count)
        *out_count = count;
    return rgb;
}

float *test_corner_radiance(animrad_scene *scene, uint32_t mesh_index, uint32_t frame,
                            size_t *out_count)
{
    return corner_values(scene, mesh_index, frame, out_count, animrad_get_corner_radiance, "get_corner_radiance");
}

float *test_corner_incoming(animrad_scene *scene, uint32_t mesh_index, uint32_t frame, size_t *out_count)
{
    return corner_values(scene, mesh_index, frame, out_count, animrad_get_corner_incoming, "get_corner_incoming");
}

void test_check_frames_match(animrad_scene *a, uint32_t frame_a, animrad_scene *b,
                             uint32_t frame_b, double relative, double absolute)
{
    test_check_values_match(test_corner_radiance, a, frame_a, b, frame_b, relative, absolute);
}

void test_check_values_match(test_corner_reader read, animrad_scene *a, uint32_t frame_a, animrad_scene *b,
                             uint32_t frame_b, double relative, double absolute)
{
    uint32_t mesh_count = animrad_scene_mesh_count(a);
    CHECK(mesh_count == animrad_scene_mesh_count(b));
    for (uint32_t mesh = 0; mesh < mesh_count; mesh++) {
        size_t count_a, count_b;
        float *rgb_a = read(a, mesh, frame_a, &count_a);
        float *rgb_b = read(b, mesh, frame_b, &count_b);
        CHECK(count_a == count_b);
        size_t mismatches = 0;
        for (size_t k = 0; k < count_a && k < count_b; k++) {
            double va = rgb_a[k], vb = rgb_b[k];
            double scale = fabs(va) > fabs(vb) ? fabs(va) : fabs(vb);
            int same = relative == 0.0 ? memcmp(&rgb_a[k], &rgb_b[k], sizeof(float)) == 0
                                       : fabs(va - vb) <= relative * scale + absolute;
            if (!same && mismatches++ == 0)
                fprintf(stderr, "mesh %u corner %zu channel %zu: frame %u reads %.9g, frame %u reads %.9g\n",
                        mesh, k / 3, k % 3, frame_a, va, frame_b, vb);
        }
        if (mismatches) {
            fprintf(stderr, "mesh %u: %zu of %zu values differ (relative %g)\n", mesh, mismatches, count_a, relative);
            test_failures++;
        }
        free(rgb_a);
        free(rgb_b);
    }
}

/* The ceiling is wall 1 of test_mesh_add_box; its middle half (in both directions) emits. */
static void light_ceiling_middle(test_mesh *room, uint32_t n, float emission)
{
    for (uint32_t j = n / 4; j < n - n / 4; j++)
        for (uint32_t i = n / 4; i < n - n / 4; i++)
            for (int a = 0; a < 3; a++)
                room->emission[3 * (size_t)(n * n + j * n + i) + a] = emission;
}

animrad_scene *test_room_scene(uint32_t wall_n, uint32_t frame_count, test_object_motion motion,
                               uint32_t first_frame)
{
    static const float object_reflectance[4] = {0.7f, 0.3f, 0.5f, 0.9f};
    static const float object_emission[4] = {2.0f, 0.0f, 4.0f, 1.0f};
    const double room_lo[3] = {0, 0, 0}, room_hi[3] = {4, 4, 3};
    const double crate_lo[3] = {2.6, 2.6, 0.3}, crate_hi[3] = {3.4, 3.4, 1.1};
    const double object_lo[3] = {0, 0, 0}, object_hi[3] = {0.8, 0.8, 0.8};
    test_mesh room = {0}, crate = {0}, object = {0};
    test_mesh_add_box(&room, room_lo, room_hi, wall_n, 0.6f, 0.0f);
    light_ceiling_middle(&room, wall_n, 1.0f);
    test_mesh_add_solid_box(&crate, crate_lo, crate_hi, 2, 0.5f, 0.0f);
    test_mesh_add_solid_box(&object, object_lo, object_hi, 2, 0.0f, 0.0f);

    animrad_scene *scene = test_scene_create(frame_count);
    animrad_mesh_desc desc = test_mesh_desc(&room, "room");
    test_add_mesh(scene, &desc);
    desc = test_mesh_desc(&crate, "crate");
    test_add_mesh(scene, &desc);

    uint32_t object_frames = motion == TEST_OBJECT_STATIC ? 1 : frame_count;
    size_t face_values = 3 * (size_t)object.face_count;
    double (*offsets)[3] = grow(NULL, object_frames, sizeof *offsets);
    float *reflectance = grow(NULL, face_values * object_frames, sizeof(float));
    float *emission = grow(NULL, face_values * object_frames, sizeof(float));
    for (uint32_t f = 0; f < object_frames; f++) {
        uint32_t step = (first_frame + (motion == TEST_OBJECT_MOVING ? f : 0)) % 4;
        offsets[f][0] = 0.5 + 0.75 * step;
        offsets[f][1] = 1.4;
        offsets[f][2] = 0.5 + 0.2 * step;
        for (size_t k = 0; k < face_values; k++) {
            reflectance[face_values * f + k] = object_reflectance[step];
            emission[face_values * f + k] = object_emission[step];
        }
    }
    float *positions = test_frames_translated(object.positions, object.vertex_count, object_frames,
                                              (const double (*)[3])offsets);
    float *normals = test_frames_repeated(object.corner_normals, 3 * (size_t)object.corner_count, object_frames);
    desc = test_mesh_desc(&object, "object");
    desc.positions = positions;
    desc.corner_normals = normals;
    desc.reflectance = reflectance;
    desc.emission = emission;
    desc.positions_per_frame = desc.reflectance_per_frame = desc.emission_per_frame =
        motion != TEST_OBJECT_STATIC;
    test_add_mesh(scene, &desc);

    free(offsets);
    free(reflectance);
    free(emission);
    free(positions);
    free(normals);
    test_mesh_free(&room);
    test_mesh_free(&crate);
    test_mesh_free(&object);
    return scene;
}

void test_mesh_add_grid_lines(test_mesh *mesh, const double origin[3], const double edge_u[3],
                              const double edge_v[3], const double *lines, uint32_t n, float reflectance,
                              float emission)
{
    uint32_t first_vertex = mesh->vertex_count;
    test_mesh_add_grid(mesh, origin, edge_u, edge_v, n, reflectance, emission);
    for (uint32_t j = 0; j <= n; j++)
        for (uint32_t i = 0; i <= n; i++)
            for (int k = 0; k < 3; k++)
                mesh->positions[3 * (size_t)(first_vertex + j * (n + 1) + i) + k] =
                    (float)(origin[k] + edge_u[k] * lines[i] + edge_v[k] * lines[j]);
}

uint32_t test_add_test_mesh(animrad_scene *scene, const test_mesh *mesh, const char *name)
{
    animrad_mesh_desc desc = test_mesh_desc(mesh, name);
    return test_add_mesh(scene, &desc);
}

animrad_shot_record *test_history(animrad_scene *scene, size_t *out_count)
{
    size_t count = 0;
    CHECK_OK(animrad_get_history(scene, NULL, 0, &count));
    animrad_shot_record *records = grow(NULL, count ? count : 1, sizeof *records);
    size_t copied = 0;
    CHECK_OK(animrad_get_history(scene, records, count, &copied));
    CHECK(copied == count);
    *out_count = count;
    return records;
}

size_t test_check_same_history(animrad_scene *a, animrad_scene *b)
{
    size_t count_a = 0, count_b = 0;
    animrad_shot_record *records_a = test_history(a, &count_a), *records_b = test_history(b, &count_b);
    CHECK(count_a == count_b);
    size_t differences = 0;
    for (size_t k = 0; k < count_a && k < count_b; k++) {
        int same = records_a[k].shooter == records_b[k].shooter && records_a[k].frame == records_b[k].frame &&
                   memcmp(&records_a[k].residual, &records_b[k].residual, sizeof(double)) == 0 &&
                   memcmp(&records_a[k].relative, &records_b[k].relative, sizeof(double)) == 0;
        if (!same && differences++ == 0)
            fprintf(stderr, "shot %zu differs: shooter %llx frame %u residual %.17g vs shooter %llx frame %u "
                    "residual %.17g\n", k, (unsigned long long)records_a[k].shooter, records_a[k].frame,
                    records_a[k].residual, (unsigned long long)records_b[k].shooter, records_b[k].frame,
                    records_b[k].residual);
    }
    CHECK(differences == 0);
    free(records_a);
    free(records_b);
    return count_a;
}

size_t test_residual_increases(animrad_scene *scene, double relative_slack, const char *label)
{
    size_t count = 0;
    animrad_shot_record *history = test_history(scene, &count);
    size_t increases = 0;
    for (size_t k = 1; k < count; k++) {
        if (!(history[k].residual <= history[k - 1].residual * (1.0 + relative_slack)) && increases++ == 0)
            fprintf(stderr, "%s: residual grew at shot %zu: %.12g -> %.12g\n", label, k, history[k - 1].residual,
                    history[k].residual);
    }
    free(history);
    return increases;
}

/* The values_per_frame elements of each selected frame of a frame-major array (malloc'd, in
 * *owned), or the array itself when it is given once. */
static const void *select_frames(const void *values, size_t element_size, size_t values_per_frame, uint8_t per_frame,
                                 const uint32_t *frames, uint32_t count, void **owned)
{
    *owned = NULL;
    if (!values || !per_frame)
        return values;
    unsigned char *selected = grow(NULL, values_per_frame * count > 0 ? values_per_frame * count : 1, element_size);
    for (uint32_t k = 0; k < count; k++)
        memcpy(selected + element_size * values_per_frame * k,
               (const unsigned char *)values + element_size * values_per_frame * frames[k], element_size * values_per_frame);
    *owned = selected;
    return selected;
}

animrad_scene *test_scene_frames(const animrad_scene *source, const uint32_t *frames, uint32_t count)
{
    for (uint32_t k = 0; k < count; k++)
        CHECK(frames[k] < animrad_scene_frame_count(source));
    animrad_scene *scene = test_scene_create(count);
    uint8_t keep_per_frame = count > 1;
    for (uint32_t m = 0; m < animrad_scene_mesh_count(source); m++) {
        animrad_mesh_desc desc;
        CHECK_OK(animrad_scene_get_mesh(source, m, &desc));
        void *positions, *normals, *reflectance, *emission, *presence;
        desc.positions = select_frames(desc.positions, sizeof(float), 3 * (size_t)desc.vertex_count,
                                       desc.positions_per_frame, frames, count, &positions);
        desc.corner_normals = select_frames(desc.corner_normals, sizeof(float), 3 * (size_t)desc.corner_count,
                                            desc.positions_per_frame, frames, count, &normals);
        desc.reflectance = select_frames(desc.reflectance, sizeof(float), 3 * (size_t)desc.face_count,
                                         desc.reflectance_per_frame, frames, count, &reflectance);
        desc.emission = select_frames(desc.emission, sizeof(float), 3 * (size_t)desc.face_count,
                                      desc.emission_per_frame, frames, count, &emission);
        desc.presence = select_frames(desc.presence, 1, 1, 1, frames, count, &presence);
        desc.positions_per_frame &= keep_per_frame;
        desc.reflectance_per_frame &= keep_per_frame;
        desc.emission_per_frame &= keep_per_frame;
        test_add_mesh(scene, &desc);
        free(positions);
        free(normals);
        free(reflectance);
        free(emission);
        free(presence);
    }
    for (uint32_t l = 0; l < animrad_scene_light_count(source); l++) {
        animrad_light_desc light;
        CHECK_OK(animrad_scene_get_light(source, l, &light));
        void *position, *direction, *intensity;
        light.position = select_frames(light.position, sizeof(float), 3, light.transform_per_frame, frames, count,
                                       &position);
        light.direction = select_frames(light.direction, sizeof(float), 3, light.transform_per_frame, frames, count,
                                        &direction);
        light.intensity = select_frames(light.intensity, sizeof(float), 3, light.intensity_per_frame, frames, count,
                                        &intensity);
        light.transform_per_frame &= keep_per_frame;
        light.intensity_per_frame &= keep_per_frame;
        animrad_result result = animrad_scene_add_light(scene, &light, NULL);
        if (result != ANIMRAD_OK) {
            fprintf(stderr, "add_light(%u) returned %s: %s\n", l, animrad_result_string(result),
                    animrad_scene_last_error(scene));
            test_failures++;
        }
        free(position);
        free(direction);
        free(intensity);
    }
    return scene;
}

uint64_t *test_shooter_sequence(animrad_scene *scene, uint32_t skip_mesh, size_t *out_length)
{
    size_t count = 0, length = 0;
    animrad_shot_record *history = test_history(scene, &count);
    uint64_t *sequence = grow(NULL, count ? count : 1, sizeof *sequence);
    for (size_t k = 0; k < count; k++)
        if ((uint32_t)(history[k].shooter >> 32) != skip_mesh)
            sequence[length++] = history[k].shooter;
    free(history);
    *out_length = length;
    return sequence;
}

animrad_options test_replay_options(void)
{
    animrad_options options;
    animrad_options_init(&options);
    options.threads = 1;
    options.patch_faces = 1;
    return options;
}

void test_solve_replay(animrad_scene *scene, const uint64_t *sequence, size_t length)
{
    animrad_options options = test_replay_options();
    test_solve_sequence(scene, &options, sequence, length);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(stats.shots == length);
}

void test_check_frames_replayed(animrad_scene *scene)
{
    size_t length = 0;
    uint64_t *sequence = test_shooter_sequence(scene, UINT32_MAX, &length);
    for (uint32_t f = 0; f < animrad_scene_frame_count(scene); f++) {
        animrad_scene *alone = test_scene_frames(scene, &f, 1);
        test_solve_replay(alone, sequence, length);
        test_check_frames_match(scene, f, alone, 0, 0, 0);
        animrad_scene_destroy(alone);
    }
    free(sequence);
}

size_t test_nonfinite_values(animrad_scene *scene)
{
    size_t nonfinite = 0;
    for (uint32_t frame = 0; frame < animrad_scene_frame_count(scene); frame++) {
        for (uint32_t mesh = 0; mesh < animrad_scene_mesh_count(scene); mesh++) {
            size_t count = 0;
            float *rgb = test_corner_radiance(scene, mesh, frame, &count);
            for (size_t k = 0; k < count; k++)
                nonfinite += !isfinite(rgb[k]);
            free(rgb);
        }
    }
    return nonfinite;
}

long test_memory_status_kib(const char *field)
{
    FILE *status = fopen("/proc/self/status", "r");
    if (!status)
        return -1;
    char line[256];
    size_t length = strlen(field);
    long kib = -1;
    while (fgets(line, sizeof line, status))
        if (strncmp(line, field, length) == 0 && line[length] == ':' && sscanf(line + length + 1, "%ld", &kib) == 1)
            break;
    fclose(status);
    return kib;
}

void test_reset_peak_memory(void)
{
    FILE *clear_refs = fopen("/proc/self/clear_refs", "w");
    if (clear_refs) {
        fputs("5", clear_refs); /* "5" resets the peak resident set size to the current one */
        fclose(clear_refs);
    }
}

#define TEST_PI 3.14159265358979323846

/* A rectangle [0, x] x [0, y] at unit height over the receiver (odd in x and in y). */
static double ff_parallel_corner(double x, double y)
{
    double a = sqrt(1 + x * x), b = sqrt(1 + y * y);
    return (x / a * atan(y / a) + y / b * atan(x / b)) / (2 * TEST_PI);
}

double test_ff_parallel_rectangle(double height, double x0, double x1, double y0, double y1)
{
    x0 /= height, x1 /= height, y0 /= height, y1 /= height;
    return ff_parallel_corner(x1, y1) - ff_parallel_corner(x0, y1) - ff_parallel_corner(x1, y0) +
           ff_parallel_corner(x0, y0);
}

/* The rectangle [0, depth] x [0, y] with the receiver opposite its corner (odd in y). */
static double ff_perpendicular_corner(double c, double depth, double y)
{
    if (y == 0)
        return 0;
    double sign = y < 0 ? -1 : 1, b = fabs(y);
    double x = depth / b, z = c / b, s = sqrt(x * x + z * z);
    return sign * (atan(1 / z) - z / s * atan(1 / s)) / (2 * TEST_PI);
}

double test_ff_perpendicular_rectangle(double c, double depth, double y0, double y1)
{
    return ff_perpendicular_corner(c, depth, y1) - ff_perpendicular_corner(c, depth, y0);
}
