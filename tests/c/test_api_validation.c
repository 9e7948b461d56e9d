/* Invalid input through the public API: every bad call returns its documented code, leaves the
 * scene unchanged and usable, and its message names the mesh and the offending element; warnings
 * (clamped reflectance, degenerate triangles, zero normals) name them too and the solve still
 * works; calls in the wrong order return ANIMRAD_ERROR_STATE; cancelling leaves a scene that solves
 * again to the same result as an uncancelled solve. Run under ASan to also prove "no crash". */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "test_util.h"

#define MESH_NAME "probe_mesh"
enum { GRID = 5, PROBE_FRAMES = 3 }; /* 36 vertices, 50 triangles, 100 corners, 25 faces */

/* Whether text holds the decimal number as a whole (not inside a longer number). */
static int contains_number(const char *text, uint32_t number)
{
    char digits[16];
    snprintf(digits, sizeof digits, "%u", number);
    size_t length = strlen(digits);
    for (const char *at = strstr(text, digits); at; at = strstr(at + 1, digits)) {
        int digit_before = at > text && isdigit((unsigned char)at[-1]);
        if (!digit_before && !isdigit((unsigned char)at[length]))
            return 1;
    }
    return 0;
}

static void probe_mesh(test_mesh *mesh)
{
    const double origin[3] = {0, 0, 0}, edge_u[3] = {1, 0, 0}, edge_v[3] = {0, 1, 0};
    memset(mesh, 0, sizeof *mesh);
    test_mesh_add_grid(mesh, origin, edge_u, edge_v, GRID, 0.5f, 0.0f);
}

/* A corruption of the probe mesh, the element numbers of which the message must name one, and
 * text it must hold as well (or NULL). */
typedef struct bad_input {
    const char *label;
    void (*corrupt)(test_mesh *mesh, animrad_mesh_desc *desc, float *per_frame);
    uint32_t elements[3];
    uint32_t element_count;
    const char *also;
} bad_input;

static void vertex_out_of_range(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->triangle_vertices[3 * 41 + 1] = m->vertex_count;
}
static void corner_out_of_range(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->triangle_corners[3 * 43 + 2] = m->corner_count;
}
static void face_out_of_range(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->triangle_faces[47] = m->face_count;
}
static void nan_position(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->positions[3 * 29 + 0] = NAN;
}
static void inf_position(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->positions[3 * 31 + 2] = -INFINITY;
}
static void nan_normal(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->corner_normals[3 * 57 + 1] = NAN;
}
static void negative_emission(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->emission[3 * 17 + 1] = -0.5f;
}
static void inf_emission(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->emission[3 * 11 + 0] = INFINITY;
}
static void negative_reflectance(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->reflectance[3 * 19 + 2] = -0.1f;
}
static void nan_reflectance(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->reflectance[3 * 23 + 0] = NAN;
}
/* Quad 14 is triangles 28 (corners 56 57 58 on its vertices 0 1 2) and 29 (corners 56 58 59 on its
 * vertices 0 2 3). Swapping triangle 29's last two corners puts corner 58 on two vertices. */
static void corner_on_two_vertices(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->triangle_corners[3 * 29 + 1] = 59;
    m->triangle_corners[3 * 29 + 2] = 58;
}
static void corner_on_two_faces(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)d, (void)p;
    m->triangle_faces[29] = 15;
}
static void no_vertices(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)m, (void)p;
    d->vertex_count = 0;
}
static void no_positions(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)m, (void)p;
    d->positions = NULL;
}
static void no_triangle_vertices(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)m, (void)p;
    d->triangle_vertices = NULL;
}
static void no_normals(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)m, (void)p;
    d->corner_normals = NULL;
}
static void no_reflectance(test_mesh *m, animrad_mesh_desc *d, float *p)
{
    (void)m, (void)p;
    d->reflectance = NULL;
}
/* Per-frame positions: valid in frames 0 and 1, NaN at vertex 29 in the last frame only. */
static void nan_position_last_frame(test_mesh *m, animrad_mesh_desc *d, float *per_frame)
{
    size_t count = 3 * (size_t)m->vertex_count;
    for (uint32_t f = 0; f < PROBE_FRAMES; f++)
        memcpy(per_frame + count * f, m->positions, count * sizeof(float));
    per_frame[count * (PROBE_FRAMES - 1) + 3 * 29 + 1] = NAN;
    d->positions = per_frame;
    d->positions_per_frame = 1; /* the caller gives per-frame normals to match */
}
/* Per-frame emission: negative at face 17 in frame 1 only. */
static void negative_emission_frame_1(test_mesh *m, animrad_mesh_desc *d, float *per_frame)
{
    size_t count = 3 * (size_t)m->face_count;
    for (uint32_t f = 0; f < PROBE_FRAMES; f++)
        memcpy(per_frame + count * f, m->emission, count * sizeof(float));
    per_frame[count * 1 + 3 * 17 + 2] = -1.0f;
    d->emission = per_frame;
    d->emission_per_frame = 1;
}

static const bad_input bad_inputs[] = {
    {"vertex index out of range", vertex_out_of_range, {41}, 1, NULL},
    {"corner index out of range", corner_out_of_range, {43}, 1, NULL},
    {"face index out of range", face_out_of_range, {47}, 1, NULL},
    {"NaN position", nan_position, {29}, 1, NULL},
    {"Inf position", inf_position, {31}, 1, NULL},
    {"NaN normal", nan_normal, {57}, 1, NULL},
    {"negative emission", negative_emission, {17}, 1, NULL},
    {"Inf emission", inf_emission, {11}, 1, NULL},
    {"negative reflectance", negative_reflectance, {19}, 1, NULL},
    {"NaN reflectance", nan_reflectance, {23}, 1, NULL},
    {"corner on two vertices", corner_on_two_vertices, {58, 29}, 2, NULL},
    {"corner on two faces", corner_on_two_faces, {56, 58, 29}, 3, NULL},
    {"no vertices", no_vertices, {0}, 0, NULL},
    {"NULL positions", no_positions, {0}, 0, NULL},
    {"NULL triangle_vertices", no_triangle_vertices, {0}, 0, NULL},
    {"NULL corner_normals", no_normals, {0}, 0, NULL},
    {"NULL reflectance", no_reflectance, {0}, 0, NULL},
    {"NaN position in the last frame", nan_position_last_frame, {29}, 1, "frame 2"},
    {"negative emission in frame 1", negative_emission_frame_1, {17}, 1, "frame 1"},
};

static void check_bad_input(const bad_input *bad)
{
    animrad_scene *scene = test_scene_create(PROBE_FRAMES);
    test_mesh mesh;
    probe_mesh(&mesh);
    animrad_mesh_desc desc = test_mesh_desc(&mesh, MESH_NAME);
    float *per_frame = calloc(3 * (size_t)mesh.corner_count * PROBE_FRAMES, sizeof(float));
    float *per_frame_normals = test_frames_repeated(mesh.corner_normals, 3 * (size_t)mesh.corner_count, PROBE_FRAMES);
    bad->corrupt(&mesh, &desc, per_frame);
    if (desc.positions_per_frame)
        desc.corner_normals = per_frame_normals;

    uint32_t index = 12345;
    animrad_result result = animrad_scene_add_mesh(scene, &desc, &index);
    const char *message = animrad_scene_last_error(scene);
    int named = bad->element_count == 0;
    for (uint32_t k = 0; k < bad->element_count; k++)
        named |= contains_number(message, bad->elements[k]);
    named &= !bad->also || strstr(message, bad->also) != NULL;
    if (result != ANIMRAD_ERROR_INVALID_ARGUMENT || !strstr(message, MESH_NAME) || !named) {
        fprintf(stderr, "%s: add_mesh returned %s, message \"%s\" (expected invalid argument naming %s",
                bad->label, animrad_result_string(result), message, MESH_NAME);
        for (uint32_t k = 0; k < bad->element_count; k++)
            fprintf(stderr, "%s%u", k ? " or " : " and ", bad->elements[k]);
        fprintf(stderr, "%s%s)\n", bad->also ? " and " : "", bad->also ? bad->also : "");
        test_failures++;
    }
    CHECK(animrad_scene_mesh_count(scene) == 0);

    /* The scene is unchanged: the intact mesh goes in as mesh 0 and the message clears. */
    test_mesh intact;
    probe_mesh(&intact);
    animrad_mesh_desc intact_desc = test_mesh_desc(&intact, MESH_NAME);
    CHECK(test_add_mesh(scene, &intact_desc) == 0);
    CHECK(strcmp(animrad_scene_last_error(scene), "") == 0);

    free(per_frame);
    free(per_frame_normals);
    test_mesh_free(&intact);
    test_mesh_free(&mesh);
    animrad_scene_destroy(scene);
}

static void check_scene_arguments(void)
{
    animrad_scene *scene = (animrad_scene *)&scene; /* any non-NULL value: must be overwritten */
    CHECK(animrad_scene_create(0, &scene) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(scene == NULL);
    CHECK(animrad_scene_create(ANIMRAD_MAX_FRAMES + 1, &scene) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(scene == NULL);
    CHECK(animrad_scene_create(1, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK_OK(animrad_scene_create(ANIMRAD_MAX_FRAMES, &scene));
    CHECK(animrad_scene_frame_count(scene) == ANIMRAD_MAX_FRAMES);
    animrad_scene_destroy(scene);

    animrad_scene_destroy(NULL);
    CHECK(animrad_scene_frame_count(NULL) == 0);
    CHECK(animrad_scene_last_error(NULL) != NULL);

    for (int code = ANIMRAD_OK; code <= ANIMRAD_ERROR_FORMAT; code++) {
        const char *text = animrad_result_string((animrad_result)code);
        CHECK(text != NULL && text[0] != '\0');
        for (int other = ANIMRAD_OK; other < code; other++)
            CHECK(text && strcmp(text, animrad_result_string((animrad_result)other)) != 0);
    }
    CHECK(animrad_result_string((animrad_result)99) != NULL);
    CHECK(animrad_version() ==
          ANIMRAD_VERSION_MAJOR * 10000u + ANIMRAD_VERSION_MINOR * 100u + ANIMRAD_VERSION_PATCH);

    scene = test_scene_create(2);
    test_mesh mesh;
    probe_mesh(&mesh);
    animrad_mesh_desc desc = test_mesh_desc(&mesh, MESH_NAME);
    CHECK(animrad_scene_add_mesh(NULL, &desc, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_scene_add_mesh(scene, NULL, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_scene_last_error(scene)[0] != '\0');
    CHECK(animrad_solve(NULL, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    animrad_result result = animrad_solve(scene, NULL); /* no mesh yet */
    CHECK(result != ANIMRAD_OK && result != ANIMRAD_ERROR_CANCELLED);
    CHECK(animrad_scene_last_error(scene)[0] != '\0');

    /* Indices are given in order; an unnamed mesh is called "mesh N" in messages. */
    uint32_t index = 12345;
    CHECK_OK(animrad_scene_add_mesh(scene, &desc, &index));
    CHECK(index == 0);
    CHECK_OK(animrad_scene_add_mesh(scene, &desc, NULL));
    desc.name = NULL;
    mesh.positions[3 * 5] = NAN;
    CHECK(animrad_scene_add_mesh(scene, &desc, &index) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(animrad_scene_last_error(scene), "mesh 2") != NULL);
    CHECK(animrad_scene_mesh_count(scene) == 2);

    animrad_mesh_desc stored;
    animrad_mesh_info info;
    CHECK(animrad_scene_get_mesh(scene, 2, &stored) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_scene_get_mesh(scene, 0, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_scene_get_mesh_info(scene, 2, &info) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK_OK(animrad_scene_get_mesh(scene, 1, &stored));
    CHECK(stored.corner_count == mesh.corner_count && strcmp(stored.name, MESH_NAME) == 0);

    test_mesh_free(&mesh);
    animrad_scene_destroy(scene);
}

static void check_warnings(void)
{
    animrad_scene *scene = test_scene_create(1);
    test_mesh mesh;
    probe_mesh(&mesh);
    mesh.reflectance[3 * 20 + 0] = 0.998f; /* below the maximum: kept */
    mesh.reflectance[3 * 21 + 0] = 1.0f;
    mesh.reflectance[3 * 22 + 1] = 7.0f;
    animrad_mesh_desc desc = test_mesh_desc(&mesh, MESH_NAME);
    uint32_t clamped_index = test_add_mesh(scene, &desc);
    uint32_t warnings_after_clamp = animrad_scene_warning_count(scene);
    CHECK(warnings_after_clamp >= 1);
    CHECK(animrad_scene_warning(scene, warnings_after_clamp) == NULL);
    const char *warning = animrad_scene_warning(scene, 0);
    CHECK(warning && strstr(warning, MESH_NAME) && contains_number(warning, 21));

    animrad_mesh_info info;
    CHECK_OK(animrad_scene_get_mesh_info(scene, clamped_index, &info));
    CHECK(info.clamped_reflectances == 2);
    CHECK(info.degenerate_triangles == 0);
    CHECK(info.is_static);
    animrad_mesh_desc stored;
    CHECK_OK(animrad_scene_get_mesh(scene, clamped_index, &stored));
    CHECK(stored.reflectance[3 * 20 + 0] == 0.998f);
    CHECK(stored.reflectance[3 * 21 + 0] == ANIMRAD_MAX_REFLECTANCE);
    CHECK(stored.reflectance[3 * 22 + 1] == ANIMRAD_MAX_REFLECTANCE);

    /* Triangle 28 collapses onto two vertices (zero area), corner 61 has a zero normal. */
    test_mesh flawed;
    probe_mesh(&flawed);
    for (size_t k = 0; k < 3 * (size_t)flawed.face_count; k++)
        flawed.emission[k] = 0.0f;
    flawed.triangle_vertices[3 * 28 + 1] = flawed.triangle_vertices[3 * 28 + 0];
    memset(flawed.corner_normals + 3 * 61, 0, 3 * sizeof(float));
    const char *flawed_name = "flawed_mesh";
    desc = test_mesh_desc(&flawed, flawed_name);
    uint32_t flawed_index = test_add_mesh(scene, &desc);
    uint32_t warning_count = animrad_scene_warning_count(scene);
    CHECK(warning_count >= warnings_after_clamp + 2);
    int names_degenerate = 0, names_normal = 0;
    for (uint32_t w = warnings_after_clamp; w < warning_count; w++) {
        warning = animrad_scene_warning(scene, w);
        CHECK(warning && strstr(warning, flawed_name));
        names_degenerate |= warning && contains_number(warning, 28);
        names_normal |= warning && contains_number(warning, 61);
    }
    CHECK(names_degenerate && names_normal);
    CHECK_OK(animrad_scene_get_mesh_info(scene, flawed_index, &info));
    CHECK(info.degenerate_triangles == 1);
    CHECK(info.clamped_reflectances == 0);

    /* A lamp over the flawed mesh: the solve works and every value is finite and lit. */
    const double lamp_origin[3] = {0, 0, 1}, lamp_u[3] = {0, 1, 0}, lamp_v[3] = {1, 0, 0};
    test_mesh lamp = {0};
    test_mesh_add_grid(&lamp, lamp_origin, lamp_u, lamp_v, 1, 0.0f, 1.0f);
    desc = test_mesh_desc(&lamp, "lamp");
    test_add_mesh(scene, &desc);
    test_solve(scene, NULL);
    size_t count = 0;
    float *rgb = test_corner_radiance(scene, flawed_index, 0, &count);
    for (size_t k = 0; k < count; k++) {
        /* Corner 57 lost its vertex to the collapse: its value is not specified beyond finite. */
        CHECK(isfinite(rgb[k]) && rgb[k] >= 0.0f);
        if (k / 3 != 57)
            CHECK(rgb[k] > 0.0f);
    }
    free(rgb);
    test_mesh_free(&lamp);
    test_mesh_free(&flawed);
    test_mesh_free(&mesh);
    animrad_scene_destroy(scene);
}

/* A lamp over the probe mesh in two frames, for the solve and result calls. */
static animrad_scene *lit_probe_scene(test_mesh *mesh)
{
    const double lamp_origin[3] = {0, 0, 1}, lamp_u[3] = {0, 1, 0}, lamp_v[3] = {1, 0, 0};
    test_mesh lamp = {0};
    test_mesh_add_grid(&lamp, lamp_origin, lamp_u, lamp_v, 1, 0.3f, 1.0f);
    probe_mesh(mesh);
    animrad_scene *scene = test_scene_create(2);
    animrad_mesh_desc desc = test_mesh_desc(mesh, MESH_NAME);
    test_add_mesh(scene, &desc);
    desc = test_mesh_desc(&lamp, "lamp");
    test_add_mesh(scene, &desc);
    test_mesh_free(&lamp);
    return scene;
}

static void check_results_unavailable(animrad_scene *scene, const test_mesh *mesh)
{
    float rgb[3 * 100];
    animrad_stats stats = {.struct_size = sizeof stats};
    size_t count = 0;
    CHECK(animrad_get_corner_radiance(scene, 0, 0, rgb, 3 * (size_t)mesh->corner_count) == ANIMRAD_ERROR_STATE);
    CHECK(animrad_scene_last_error(scene)[0] != '\0');
    CHECK(animrad_get_stats(scene, &stats) == ANIMRAD_ERROR_STATE);
    CHECK(animrad_get_history(scene, NULL, 0, &count) == ANIMRAD_ERROR_STATE);
}

/* A process alone exchanges nothing: these must never be called. */
static void no_allgather(void *user_data, double *data, const size_t *part_first)
{
    (void)user_data, (void)data, (void)part_first;
    CHECK(!"allgather called by a process alone");
}
static void no_broadcast(void *user_data, void *data, size_t bytes, uint32_t root)
{
    (void)user_data, (void)data, (void)bytes, (void)root;
    CHECK(!"broadcast called by a process alone");
}
static void no_gather(void *user_data, const double *part, size_t count, double *all, const size_t *part_first,
                      uint32_t root)
{
    (void)user_data, (void)part, (void)count, (void)all, (void)part_first, (void)root;
    CHECK(!"gather called by a process alone");
}

/* A distribution names a rank of its size, of at most ANIMRAD_MAX_PROCESSES, and every exchange. */
static void check_distributions(animrad_scene *scene)
{
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    animrad_distribution bad[] = {
        {.rank = 0, .size = 0, .allgather = no_allgather, .broadcast = no_broadcast, .gather = no_gather},
        {.rank = 2, .size = 2, .allgather = no_allgather, .broadcast = no_broadcast, .gather = no_gather},
        {.rank = 0, .size = ANIMRAD_MAX_PROCESSES + 1, .allgather = no_allgather, .broadcast = no_broadcast,
         .gather = no_gather},
        {.rank = 1, .size = 2, .allgather = no_allgather, .broadcast = no_broadcast},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        experimental.distribution = &bad[i];
        CHECK(animrad_solve_experimental(scene, NULL, &experimental) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        CHECK(contains_number(animrad_scene_last_error(scene), bad[i].size));
    }
    CHECK(strstr(animrad_scene_last_error(scene), "missing") != NULL);
}

/* A distribution of one process solves as no distribution does, bitwise, and exchanges nothing. */
static void check_process_alone(void)
{
    test_mesh mesh;
    animrad_scene *scene = lit_probe_scene(&mesh);
    float plain[3 * 100], alone[3 * 100];
    size_t floats = 3 * (size_t)mesh.corner_count;
    test_solve(scene, NULL);
    CHECK_OK(animrad_get_corner_radiance(scene, 0, 1, plain, floats));
    animrad_distribution one = {.rank = 0, .size = 1, .allgather = no_allgather, .broadcast = no_broadcast,
                                .gather = no_gather};
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.distribution = &one;
    CHECK_OK(animrad_solve_experimental(scene, NULL, &experimental));
    CHECK_OK(animrad_get_corner_radiance(scene, 0, 1, alone, floats));
    CHECK(memcmp(plain, alone, floats * sizeof *plain) == 0);
    animrad_scene_destroy(scene);
}

static void check_solve_and_results(void)
{
    test_mesh mesh;
    animrad_scene *scene = lit_probe_scene(&mesh);
    check_results_unavailable(scene, &mesh);

    animrad_options options;
    animrad_options_init(&options);
    options.samples = 1025;
    CHECK(animrad_solve(scene, &options) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    options.samples = 0;
    options.tolerance = NAN;
    CHECK(animrad_solve(scene, &options) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    options.tolerance = -1.0;
    CHECK(animrad_solve(scene, &options) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    options.tolerance = 0.0;
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.shooter_sequence_length = 3;
    CHECK(animrad_solve_experimental(scene, &options, &experimental) == ANIMRAD_ERROR_INVALID_ARGUMENT); /* NULL */
    const uint64_t bad_mesh[2] = {animrad_face_id(1, 0), animrad_face_id(2, 0)};
    const uint64_t bad_face[2] = {animrad_face_id(1, 0), animrad_face_id(0, mesh.face_count)};
    experimental.shooter_sequence = bad_mesh;
    experimental.shooter_sequence_length = 2;
    CHECK(animrad_solve_experimental(scene, &options, &experimental) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    experimental.shooter_sequence = bad_face;
    CHECK(animrad_solve_experimental(scene, &options, &experimental) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(contains_number(animrad_scene_last_error(scene), mesh.face_count));
    /* Structs of another layout (a caller built against another version) are refused, naming both
     * sizes and the way out. */
    options.struct_size = (uint32_t)sizeof options - 8;
    CHECK(animrad_solve(scene, &options) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(contains_number(animrad_scene_last_error(scene), (uint32_t)sizeof options - 8));
    CHECK(contains_number(animrad_scene_last_error(scene), (uint32_t)sizeof options));
    CHECK(strstr(animrad_scene_last_error(scene), "animrad_options_init()") != NULL);
    animrad_options_init(&options);
    experimental.struct_size = 0;
    CHECK(animrad_solve_experimental(scene, &options, &experimental) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(animrad_scene_last_error(scene), "animrad_experimental_options_init()") != NULL);
    check_distributions(scene);
    check_results_unavailable(scene, &mesh);

    test_solve(scene, NULL);
    size_t floats = 3 * (size_t)mesh.corner_count;
    float rgb[3 * 100];
    CHECK_OK(animrad_get_corner_radiance(scene, 0, 1, rgb, floats));
    CHECK(animrad_get_corner_radiance(scene, 2, 0, rgb, floats) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(contains_number(animrad_scene_last_error(scene), 2));
    CHECK(animrad_get_corner_radiance(scene, 0, 2, rgb, floats) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_get_corner_radiance(scene, 0, 0, rgb, floats - 1) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_get_corner_radiance(scene, 0, 0, NULL, floats) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_get_corner_radiance(NULL, 0, 0, rgb, floats) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_get_stats(scene, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    animrad_stats stats = {.struct_size = sizeof stats - 4};
    CHECK(animrad_get_stats(scene, &stats) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(contains_number(animrad_scene_last_error(scene), (uint32_t)sizeof stats - 4));
    CHECK(contains_number(animrad_scene_last_error(scene), (uint32_t)sizeof stats));
    CHECK(stats.shots == 0); /* nothing written */
    stats.struct_size = sizeof stats;
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(stats.shots >= 2 && stats.struct_size == sizeof stats);
    animrad_experimental_stats experimental_stats = {.struct_size = 0};
    CHECK(animrad_get_experimental_stats(scene, &experimental_stats) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    experimental_stats.struct_size = sizeof experimental_stats;
    CHECK_OK(animrad_get_experimental_stats(scene, &experimental_stats));
    size_t count = 0;
    CHECK(animrad_get_history(scene, NULL, 5, &count) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_get_history(scene, NULL, 0, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    /* A short buffer gets the first records and the full count. */
    animrad_shot_record first;
    CHECK_OK(animrad_get_history(scene, &first, 1, &count));
    CHECK(count >= 2);

    /* After a solve no mesh can be added, and the failed call changes nothing. */
    animrad_mesh_desc desc = test_mesh_desc(&mesh, "late_mesh");
    CHECK(animrad_scene_add_mesh(scene, &desc, NULL) == ANIMRAD_ERROR_STATE);
    CHECK(animrad_scene_mesh_count(scene) == 2);
    CHECK_OK(animrad_get_corner_radiance(scene, 0, 1, rgb, floats));

    test_mesh_free(&mesh);
    animrad_scene_destroy(scene);
}

typedef struct progress_log {
    uint64_t cancel_at;  /* cancel when this many shots are done; 0 = never */
    uint64_t calls;
    uint64_t last_shots;
    int out_of_order;    /* shots not 1, 2, 3, ... or values out of range */
} progress_log;

static int log_progress(void *user_data, double fraction, uint64_t shots, double residual)
{
    progress_log *log = user_data;
    log->calls++;
    if (shots != log->last_shots + 1 || !(fraction >= 0.0 && fraction <= 1.0) || !(residual >= 0.0))
        log->out_of_order = 1;
    log->last_shots = shots;
    return log->cancel_at != 0 && shots >= log->cancel_at;
}

static animrad_result solve_logged(animrad_scene *scene, progress_log *log)
{
    animrad_options options;
    animrad_options_init(&options);
    options.max_shots = 30;
    options.progress = log_progress;
    options.progress_user_data = log;
    log->calls = log->last_shots = 0;
    log->out_of_order = 0;
    return animrad_solve(scene, &options);
}

static void check_cancel(void)
{
    test_mesh mesh, reference_mesh;
    animrad_scene *cancelled = lit_probe_scene(&mesh);
    animrad_scene *reference = lit_probe_scene(&reference_mesh);

    progress_log log = {3, 0, 0, 0};
    CHECK(solve_logged(cancelled, &log) == ANIMRAD_ERROR_CANCELLED);
    CHECK(log.calls == 3 && !log.out_of_order);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(cancelled, &stats));
    CHECK(stats.cancelled == 1);
    CHECK(stats.shots == 3);
    CHECK(stats.seconds_bvh > 0 && stats.seconds_bvh <= stats.seconds_build); /* the first solve builds them */
    size_t count = 0;
    CHECK_OK(animrad_get_history(cancelled, NULL, 0, &count));
    CHECK(count == 3);
    size_t floats = 0;
    float *partial = test_corner_radiance(cancelled, 0, 1, &floats);
    for (size_t k = 0; k < floats; k++)
        CHECK(isfinite(partial[k]) && partial[k] >= 0.0f);
    free(partial);

    log.cancel_at = 0;
    CHECK_OK(solve_logged(cancelled, &log));
    CHECK(log.calls == 30 && !log.out_of_order);
    CHECK_OK(animrad_get_stats(cancelled, &stats));
    CHECK(stats.cancelled == 0);
    CHECK(stats.shots == 30);
    CHECK(stats.seconds_bvh == 0); /* solving again reuses the BVHs */
    CHECK_OK(solve_logged(reference, &log));
    for (uint32_t f = 0; f < 2; f++)
        test_check_frames_match(cancelled, f, reference, f, 0.0, 0.0);

    test_mesh_free(&mesh);
    test_mesh_free(&reference_mesh);
    animrad_scene_destroy(cancelled);
    animrad_scene_destroy(reference);
}

/* The memory estimates validate their arguments like every other call. */
static void check_estimate_arguments(void)
{
    uint64_t bytes = 1;
    animrad_mesh_counts counts;
    memset(&counts, 0, sizeof counts);
    CHECK(animrad_estimate_memory(1, &counts, 1, 0, NULL, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_estimate_memory(1, NULL, 1, 0, NULL, &bytes) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_estimate_memory(0, &counts, 1, 0, NULL, &bytes) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_estimate_memory(ANIMRAD_MAX_FRAMES + 1, &counts, 1, 0, NULL, &bytes) ==
          ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK_OK(animrad_estimate_memory(1, NULL, 0, 0, NULL, &bytes));
    CHECK(animrad_scene_estimate_memory(NULL, NULL, &bytes) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    animrad_scene *scene = test_scene_create(2);
    CHECK(animrad_scene_estimate_memory(scene, NULL, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK_OK(animrad_scene_estimate_memory(scene, NULL, &bytes));
    CHECK(animrad_memory_budget() > 0);
    animrad_scene_destroy(scene);
}

/* A spot's falloff is NONE or COSINE; anything else is refused naming the light. */
static void check_spot_falloff(void)
{
    animrad_scene *scene = test_scene_create(1);
    const float position[3] = {0, 0, 1}, direction[3] = {0, 0, -1}, intensity[3] = {1, 1, 1};
    animrad_light_desc spot = {.name = "odd spot", .type = ANIMRAD_LIGHT_SPOT, .position = position,
                               .direction = direction, .intensity = intensity, .spot_angle = 1.0f,
                               .spot_falloff = (animrad_spot_falloff)2};
    CHECK(animrad_scene_add_light(scene, &spot, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(animrad_scene_last_error(scene), "odd spot") != NULL);
    CHECK(strstr(animrad_scene_last_error(scene), "spot_falloff") != NULL);
    CHECK(animrad_scene_light_count(scene) == 0);
    spot.spot_falloff = ANIMRAD_SPOT_FALLOFF_COSINE;
    CHECK_OK(animrad_scene_add_light(scene, &spot, NULL));
    spot.spot_falloff = ANIMRAD_SPOT_FALLOFF_NONE;
    CHECK_OK(animrad_scene_add_light(scene, &spot, NULL));
    animrad_light_desc stored;
    CHECK_OK(animrad_scene_get_light(scene, 0, &stored));
    CHECK(stored.spot_falloff == ANIMRAD_SPOT_FALLOFF_COSINE);
    animrad_scene_destroy(scene);
}

/* A distant set: every bad count, direction or intensity is refused naming the light (and, for a
 * value, the direction and frame); a good one is stored with its directions normalised. */
static void check_distant_set(void)
{
    animrad_scene *scene = test_scene_create(2);
    float directions[6] = {0, 0, -2, 1, 0, -1};
    float intensity[12] = {1, 1, 1, 0, 0, 0, 2, 2, 2, 0.5f, 0.5f, 0.5f};
    animrad_light_desc set = {.name = "sky", .type = ANIMRAD_LIGHT_DISTANT_SET, .direction = directions,
                              .intensity = intensity, .intensity_per_frame = 1, .direction_count = 2};
    /* What each case k below spoils, and what the message must say. */
    static const char *const needles[] = {"direction_count 0", "fixed", "direction 1 in frame 0 is zero",
                                          "intensity 1 in frame 1 is negative",
                                          "intensity 0 in frame 0 is not finite", "must be 0"};
    for (size_t k = 0; k < sizeof needles / sizeof needles[0]; k++) {
        animrad_light_desc bad = set;
        float bad_directions[6], bad_intensity[12];
        memcpy(bad_directions, directions, sizeof directions);
        memcpy(bad_intensity, intensity, sizeof intensity);
        bad.direction = bad_directions;
        bad.intensity = bad_intensity;
        if (k == 0)
            bad.direction_count = 0;
        else if (k == 1)
            bad.transform_per_frame = 1;
        else if (k == 2)
            bad_directions[3] = bad_directions[4] = bad_directions[5] = 0;
        else if (k == 3)
            bad_intensity[9 + 1] = -1;
        else if (k == 4)
            bad_intensity[0] = NAN;
        else
            bad.type = ANIMRAD_LIGHT_SUN;
        CHECK(animrad_scene_add_light(scene, &bad, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(animrad_scene_last_error(scene), "sky") != NULL);
        if (strstr(animrad_scene_last_error(scene), needles[k]) == NULL)
            fprintf(stderr, "distant set case %zu: '%s' lacks '%s'\n", k, animrad_scene_last_error(scene), needles[k]);
        CHECK(strstr(animrad_scene_last_error(scene), needles[k]) != NULL);
    }
    set.direction_count = ANIMRAD_MAX_DIRECTIONS + 1;
    CHECK(animrad_scene_add_light(scene, &set, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_scene_light_count(scene) == 0);
    set.direction_count = 2;
    CHECK_OK(animrad_scene_add_light(scene, &set, NULL));
    animrad_light_desc stored;
    CHECK_OK(animrad_scene_get_light(scene, 0, &stored));
    CHECK(stored.direction_count == 2 && stored.direction[2] == -1.0f && stored.intensity[11] == 0.5f);
    CHECK(fabs(stored.direction[3] - 0.70710678) < 1e-6);
    animrad_scene_destroy(scene);
}

/* What the library reports about its structs and limits is what this header says. */
static void check_api_info(void)
{
    CHECK(animrad_version() == ANIMRAD_VERSION);
    CHECK(ANIMRAD_VERSION == 500);
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_MESH_DESC) == sizeof(animrad_mesh_desc));
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_MESH_INFO) == sizeof(animrad_mesh_info));
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_LIGHT_DESC) == sizeof(animrad_light_desc));
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_MESH_COUNTS) == sizeof(animrad_mesh_counts));
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_OPTIONS) == sizeof(animrad_options));
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_STATS) == sizeof(animrad_stats));
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_SHOT_RECORD) == sizeof(animrad_shot_record));
    CHECK(animrad_struct_size(ANIMRAD_STRUCT_LIMITS) == sizeof(animrad_limits));
    CHECK(animrad_struct_size((animrad_struct)8) == 0);
    CHECK(animrad_struct_size((animrad_struct)-1) == 0);

    animrad_limits limits;
    memset(&limits, 0, sizeof limits);
    CHECK(animrad_get_limits(NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_get_limits(&limits) == ANIMRAD_ERROR_INVALID_ARGUMENT); /* struct_size 0 */
    CHECK(limits.max_samples == 0);
    limits.struct_size = sizeof limits;
    CHECK_OK(animrad_get_limits(&limits));
    CHECK(limits.max_frames == ANIMRAD_MAX_FRAMES && limits.max_threads == ANIMRAD_MAX_THREADS);
    CHECK(limits.max_patch_faces == ANIMRAD_MAX_PATCH_FACES && limits.max_samples == ANIMRAD_MAX_SAMPLES);
    CHECK(limits.max_samples == 1024 && limits.max_patch_faces == 256 && limits.max_threads == 1024);
    CHECK(limits.default_samples == ANIMRAD_DEFAULT_SAMPLES && limits.default_samples == 16);
    CHECK(limits.default_patch_faces == ANIMRAD_DEFAULT_PATCH_FACES && limits.default_patch_faces == 64);
    CHECK(limits.default_tolerance == ANIMRAD_DEFAULT_TOLERANCE && limits.default_tolerance == 1e-3);
    CHECK(limits.max_reflectance == ANIMRAD_MAX_REFLECTANCE && limits.max_coordinate == ANIMRAD_MAX_COORDINATE &&
          limits.max_radiance == ANIMRAD_MAX_RADIANCE);

    /* The initialisers: all defaults, the struct's own size. */
    animrad_options options;
    memset(&options, 0xff, sizeof options);
    animrad_options_init(&options);
    CHECK(options.struct_size == sizeof options && options.samples == 0 && options.progress == NULL);
    animrad_experimental_options experimental;
    memset(&experimental, 0xff, sizeof experimental);
    animrad_experimental_options_init(&experimental);
    CHECK(experimental.struct_size == sizeof experimental && experimental.shooter_sequence == NULL);
    /* The estimates take options of this layout only. */
    uint64_t bytes = 0;
    options.struct_size = 0;
    CHECK(animrad_estimate_memory(1, NULL, 0, 0, &options, &bytes) == ANIMRAD_ERROR_INVALID_ARGUMENT);
}

int main(void)
{
    for (size_t k = 0; k < sizeof bad_inputs / sizeof bad_inputs[0]; k++)
        check_bad_input(&bad_inputs[k]);
    check_scene_arguments();
    check_warnings();
    check_solve_and_results();
    check_process_alone();
    check_cancel();
    check_estimate_arguments();
    check_spot_falloff();
    check_distant_set();
    check_api_info();
    return test_finish("test_api_validation");
}
