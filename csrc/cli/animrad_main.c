/*
 * animrad — solves a scene file (docs/scene-format.md) without Blender, for solver work,
 * profiling and benchmarks. Prints a summary; optionally writes the corner radiance of every
 * frame (results file, same document) and a JSON of the solve statistics and shot history.
 *
 * Built with -DANIMRAD_MPI=ON, `mpirun -np N animrad SCENE` shares the solve between N processes
 * (processes.h): the results are bitwise those of one process; the first process writes them.
 *
 * Exit status: 0 solved, 1 solve, file or format error, 2 usage error.
 */
#define _POSIX_C_SOURCE 200809L

#include "animrad.h"
#include "animrad_experimental.h"
#include "processes.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

enum { EXIT_SOLVED = 0, EXIT_ERROR = 1, EXIT_USAGE = 2 };

static const char usage_text[] =
    "usage: animrad SCENE.animrad [options]\n"
    "\n"
    "Solves every frame of a scene file and prints a summary.\n"
    "\n"
    "options:\n"
    "  --mode simultaneous|per-frame  one shooter order for all frames, or each frame alone\n"
    "                                 [simultaneous]\n"
    "  --max-shots N      stop after N shots (per frame in per-frame mode)\n"
    "  --tolerance T      stop when unshot / initial unshot power <= T in every frame\n"
    "                     (per independent part of a frame: animrad.h)\n"
    "  --samples K        shooter samples (visibility rays per receiver), 1..1024 [16]\n"
    "  --patch-faces N    most coplanar faces shot together as one patch, each with its own\n"
    "                     radiance, 1..256 (1: single-face shooting) [64]\n"
    "  --threads N        worker threads [0 = all cores]\n"
    "  --seed S           rotates the sample pattern [0]\n"
    "  --ambient          add the ambient term to the results\n"
    "  --overshoot        shoot the ambient estimate too\n"
    "  --opening R        a patch's node is one source where its radius < R * distance,\n"
    "                     nearer it shoots face by face (0, 1] [0 = the library's default]\n"
    "  --link-memory MB   most memory kept for links (what receivers take from a patch, traced\n"
    "                     once for all its shots) [0 = a quarter of the machine's]\n"
    "  --no-links         keep no links: trace every shot (the same results, slower)\n"
    "  --whole-faces      split no face where a surface hangs just off it (faster, and\n"
    "                     wrong there: docs/ALGORITHM.md 9b)\n"
    "  --flat-patches     no curved clusters: a face of a curved surface shoots alone\n"
    "                     (slower, for comparison: docs/ALGORITHM.md 4)\n"
    "  --results OUT.bin  write the corner radiance of every mesh and frame\n"
    "  --stats STATS.json write the statistics and the shot history\n"
    "  --quiet            print nothing but errors\n"
    "  --help             show this text\n"
    "\n"
    "Zero values of --max-shots and --tolerance mean the library's defaults.\n"
    "Built with -DANIMRAD_MPI=ON, `mpirun -np N animrad SCENE ...` shares the solve between N\n"
    "processes (--threads each); the results are bitwise those of one process.\n"
    "File formats: docs/scene-format.md. Exit status: 0 solved, 1 error, 2 usage error.\n";

typedef struct cli_arguments {
    const char *scene_path;
    const char *results_path;
    const char *stats_path;
    int quiet;
    animrad_options options;
    animrad_experimental_options experimental; /* --overshoot */
} cli_arguments;

#if defined(__GNUC__)
#define PRINTF_LIKE __attribute__((format(printf, 1, 2)))
#else
#define PRINTF_LIKE
#endif

static void print_message(const char *prefix, const char *format, va_list args)
{
    fputs(prefix, stderr);
    vfprintf(stderr, format, args);
    fputc('\n', stderr);
}

static int PRINTF_LIKE usage_error(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    print_message("animrad: ", format, args);
    va_end(args);
    fputs("Try 'animrad --help'.\n", stderr);
    return EXIT_USAGE;
}

static int PRINTF_LIKE fail(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    print_message("animrad: error: ", format, args);
    va_end(args);
    return EXIT_ERROR;
}

/* A decimal integer in 0..max, nothing else (no sign, no spaces, no trailing characters). */
static int parse_unsigned(const char *text, uint64_t max, uint64_t *out)
{
    if (text[0] < '0' || text[0] > '9')
        return 0;
    char *end;
    errno = 0;
    unsigned long long value = strtoull(text, &end, 10);
    if (errno != 0 || *end != '\0' || value > max)
        return 0;
    *out = value;
    return 1;
}

/* A finite decimal number >= 0 (no sign, no spaces). */
static int parse_nonnegative(const char *text, double *out)
{
    if ((text[0] < '0' || text[0] > '9') && text[0] != '.')
        return 0;
    char *end;
    errno = 0;
    double value = strtod(text, &end);
    if (end == text || *end != '\0' || errno != 0 || !isfinite(value) || value < 0)
        return 0;
    *out = value;
    return 1;
}

static int parse_u32_option(const char *name, const char *value, uint32_t *out)
{
    uint64_t parsed;
    if (!parse_unsigned(value, UINT32_MAX, &parsed))
        return usage_error("%s needs a whole number from 0 to 4294967295, not '%s'", name, value);
    *out = (uint32_t)parsed;
    return EXIT_SOLVED;
}

typedef enum option_id {
    OPTION_MODE,
    OPTION_MAX_SHOTS,
    OPTION_TOLERANCE,
    OPTION_SAMPLES,
    OPTION_PATCH_FACES,
    OPTION_THREADS,
    OPTION_SEED,
    OPTION_RESULTS,
    OPTION_STATS,
    OPTION_AMBIENT,
    OPTION_OVERSHOOT,
    OPTION_OPENING,
    OPTION_LINK_MEMORY,
    OPTION_NO_LINKS,
    OPTION_WHOLE_FACES,
    OPTION_FLAT_PATCHES,
    OPTION_QUIET,
    OPTION_HELP
} option_id;

static const struct {
    const char *name;
    option_id id;
    int takes_value;
} option_table[] = {
    {"--mode", OPTION_MODE, 1},       {"--max-shots", OPTION_MAX_SHOTS, 1}, {"--tolerance", OPTION_TOLERANCE, 1},
    {"--samples", OPTION_SAMPLES, 1}, {"--patch-faces", OPTION_PATCH_FACES, 1}, {"--threads", OPTION_THREADS, 1},     {"--seed", OPTION_SEED, 1},
    {"--results", OPTION_RESULTS, 1}, {"--stats", OPTION_STATS, 1},         {"--ambient", OPTION_AMBIENT, 0},
    {"--overshoot", OPTION_OVERSHOOT, 0}, {"--opening", OPTION_OPENING, 1}, {"--quiet", OPTION_QUIET, 0},
    {"--link-memory", OPTION_LINK_MEMORY, 1}, {"--no-links", OPTION_NO_LINKS, 0},
    {"--whole-faces", OPTION_WHOLE_FACES, 0}, {"--flat-patches", OPTION_FLAT_PATCHES, 0}, {"--help", OPTION_HELP, 0},
    {"-h", OPTION_HELP, 0},
};

/* Applies one option; value is NULL for flags. Returns EXIT_SOLVED or EXIT_USAGE. */
static int apply_option(cli_arguments *args, option_id id, const char *name, const char *value)
{
    animrad_options *o = &args->options;
    switch (id) {
    case OPTION_MODE:
        if (strcmp(value, "simultaneous") == 0)
            o->mode = ANIMRAD_MODE_SIMULTANEOUS;
        else if (strcmp(value, "per-frame") == 0)
            o->mode = ANIMRAD_MODE_PER_FRAME;
        else
            return usage_error("--mode is simultaneous or per-frame, not '%s'", value);
        return EXIT_SOLVED;
    case OPTION_MAX_SHOTS:
        if (!parse_unsigned(value, UINT64_MAX, &o->max_shots))
            return usage_error("--max-shots needs a whole number >= 0, not '%s'", value);
        return EXIT_SOLVED;
    case OPTION_TOLERANCE:
        if (!parse_nonnegative(value, &o->tolerance))
            return usage_error("--tolerance needs a finite number >= 0, not '%s'", value);
        return EXIT_SOLVED;
    case OPTION_SAMPLES: return parse_u32_option(name, value, &o->samples);
    case OPTION_PATCH_FACES: return parse_u32_option(name, value, &o->patch_faces);
    case OPTION_THREADS: return parse_u32_option(name, value, &o->threads);
    case OPTION_SEED: return parse_u32_option(name, value, &o->seed);
    case OPTION_RESULTS: args->results_path = value; return EXIT_SOLVED;
    case OPTION_STATS: args->stats_path = value; return EXIT_SOLVED;
    case OPTION_AMBIENT: o->ambient = 1; return EXIT_SOLVED;
    case OPTION_OVERSHOOT: args->experimental.overshoot = 1; return EXIT_SOLVED;
    case OPTION_OPENING:
        if (!parse_nonnegative(value, &args->experimental.opening) || args->experimental.opening > 1)
            return usage_error("--opening needs a number in [0, 1], not '%s'", value);
        return EXIT_SOLVED;
    case OPTION_LINK_MEMORY: {
        uint64_t megabytes = 0;
        if (!parse_unsigned(value, UINT64_MAX >> 20, &megabytes))
            return usage_error("--link-memory needs a whole number of megabytes >= 0, not '%s'", value);
        args->experimental.link_budget = megabytes << 20;
        return EXIT_SOLVED;
    }
    case OPTION_NO_LINKS: args->experimental.no_links = 1; return EXIT_SOLVED;
    case OPTION_WHOLE_FACES: args->experimental.whole_faces = 1; return EXIT_SOLVED;
    case OPTION_FLAT_PATCHES: args->experimental.flat_patches = 1; return EXIT_SOLVED;
    case OPTION_QUIET: args->quiet = 1; return EXIT_SOLVED;
    case OPTION_HELP: fputs(usage_text, stdout); return -1;
    }
    return EXIT_USAGE;
}

/* Fills *args from argv. Returns EXIT_SOLVED to go on, EXIT_USAGE after a message, or -1 when
 * --help was printed. An option takes its value as the next argument or after '='. */
static int parse_arguments(int argc, char **argv, cli_arguments *args)
{
    memset(args, 0, sizeof *args);
    animrad_options_init(&args->options);
    animrad_experimental_options_init(&args->experimental);
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (arg[0] != '-') {
            if (args->scene_path)
                return usage_error("unexpected argument '%s' (only one scene file)", arg);
            args->scene_path = arg;
            continue;
        }
        const char *equals = strchr(arg, '=');
        size_t name_length = equals ? (size_t)(equals - arg) : strlen(arg);
        size_t option = 0, option_count = sizeof option_table / sizeof option_table[0];
        while (option < option_count && (strlen(option_table[option].name) != name_length ||
                                         strncmp(option_table[option].name, arg, name_length) != 0))
            option++;
        if (option == option_count)
            return usage_error("unknown option '%.*s'", (int)name_length, arg);
        const char *name = option_table[option].name, *value = NULL;
        if (option_table[option].takes_value) {
            value = equals ? equals + 1 : (i + 1 < argc ? argv[++i] : NULL);
            if (!value)
                return usage_error("%s needs a value", name);
        } else if (equals) {
            return usage_error("%s takes no value", name);
        }
        int status = apply_option(args, option_table[option].id, name, value);
        if (status != EXIT_SOLVED)
            return status;
    }
    if (!args->scene_path)
        return usage_error("no scene file given");
    return EXIT_SOLVED;
}

static double now_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Progress on a terminal only, at most once per percent, so logs and pipes stay clean. */
typedef struct progress_state {
    double last_fraction;
    int printed;
} progress_state;

static int show_progress(void *user_data, double fraction, uint64_t shots, double residual)
{
    progress_state *state = user_data;
    if (fraction - state->last_fraction >= 0.01 || fraction >= 1.0) {
        fprintf(stderr, "\r%5.1f%%  %llu shots  residual %.3g ", 100.0 * fraction, (unsigned long long)shots,
                residual);
        state->last_fraction = fraction;
        state->printed = 1;
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * Results file: little-endian whatever the host.
 * ------------------------------------------------------------------------------------------- */

static int put_u32(FILE *file, uint32_t value)
{
    uint8_t bytes[4] = {(uint8_t)value, (uint8_t)(value >> 8), (uint8_t)(value >> 16), (uint8_t)(value >> 24)};
    return fwrite(bytes, 1, sizeof bytes, file) == sizeof bytes;
}

static int put_f32(FILE *file, float value)
{
    uint32_t bits;
    memcpy(&bits, &value, sizeof bits);
    return put_u32(file, bits);
}

/* Header, then for each mesh, for each frame, corner_count * 3 floats. */
static int write_results_data(FILE *file, animrad_scene *scene, char *error, size_t error_capacity)
{
    static const char magic[8] = {'A', 'N', 'I', 'M', 'R', 'E', 'S', '\0'};
    uint32_t frames = animrad_scene_frame_count(scene), meshes = animrad_scene_mesh_count(scene);
    int ok = fwrite(magic, 1, sizeof magic, file) == sizeof magic && put_u32(file, 2) && put_u32(file, frames) &&
             put_u32(file, meshes);
    uint32_t max_corners = 0;
    for (uint32_t m = 0; ok && m < meshes; m++) {
        animrad_mesh_desc desc;
        ok = animrad_scene_get_mesh(scene, m, &desc) == ANIMRAD_OK && put_u32(file, desc.corner_count);
        if (ok && desc.corner_count > max_corners)
            max_corners = desc.corner_count;
    }
    if (!ok) {
        snprintf(error, error_capacity, "%s", strerror(errno));
        return 0;
    }
    float *rgb = malloc((size_t)max_corners * 3 * sizeof *rgb);
    if (!rgb) {
        snprintf(error, error_capacity, "out of memory");
        return 0;
    }
    /* The outgoing radiance, then the incoming light (what a textured display multiplies). */
    for (uint32_t m = 0; ok && m < 2 * meshes; m++) {
        animrad_mesh_desc desc;
        animrad_scene_get_mesh(scene, m % meshes, &desc);
        size_t count = (size_t)desc.corner_count * 3;
        for (uint32_t f = 0; ok && f < frames; f++) {
            animrad_result result = m < meshes ? animrad_get_corner_radiance(scene, m, f, rgb, count)
                                               : animrad_get_corner_incoming(scene, m - meshes, f, rgb, count);
            if (result != ANIMRAD_OK) {
                snprintf(error, error_capacity, "%s", animrad_scene_last_error(scene));
                free(rgb);
                return 0;
            }
            for (size_t i = 0; ok && i < count; i++)
                ok = put_f32(file, rgb[i]);
        }
    }
    free(rgb);
    if (!ok)
        snprintf(error, error_capacity, "%s", strerror(errno));
    return ok;
}

/* ---------------------------------------------------------------------------------------------
 * Stats JSON
 * ------------------------------------------------------------------------------------------- */

static void json_string(FILE *file, const char *text)
{
    fputc('"', file);
    for (const unsigned char *c = (const unsigned char *)text; *c; c++) {
        if (*c == '"' || *c == '\\')
            fprintf(file, "\\%c", *c);
        else if (*c < 0x20)
            fprintf(file, "\\u%04x", *c);
        else
            fputc(*c, file);
    }
    fputc('"', file);
}

/* JSON has no NaN or infinity: those become null. */
static void json_number(FILE *file, double value)
{
    if (isfinite(value))
        fprintf(file, "%.17g", value);
    else
        fputs("null", file);
}

static void json_u64_field(FILE *file, const char *name, uint64_t value)
{
    fprintf(file, "  \"%s\": %llu,\n", name, (unsigned long long)value);
}

static void json_double_field(FILE *file, const char *name, double value)
{
    fprintf(file, "  \"%s\": ", name);
    json_number(file, value);
    fputs(",\n", file);
}

static void write_stats_data(FILE *file, const cli_arguments *args, const animrad_scene *scene,
                             const animrad_stats *stats, const animrad_experimental_stats *experimental_stats,
                             const animrad_shot_record *history, size_t history_count, double seconds_read)
{
    const animrad_options *o = &args->options;
    fputs("{\n  \"scene\": ", file);
    json_string(file, args->scene_path);
    fputs(",\n  \"options\": {\"mode\": ", file);
    json_string(file, o->mode == ANIMRAD_MODE_PER_FRAME ? "per-frame" : "simultaneous");
    fprintf(file, ", \"max_shots\": %llu, \"tolerance\": ", (unsigned long long)o->max_shots);
    json_number(file, o->tolerance);
    fprintf(file, ", \"samples\": %u, \"patch_faces\": %u, \"threads\": %u, \"seed\": %u, \"ambient\": %s, "
                  "\"overshoot\": %s, \"links\": %s, \"whole_faces\": %s, \"flat_patches\": %s, \"opening\": ",
            o->samples, o->patch_faces, o->threads, o->seed, o->ambient ? "true" : "false",
            args->experimental.overshoot ? "true" : "false", args->experimental.no_links ? "false" : "true",
            args->experimental.whole_faces ? "true" : "false", args->experimental.flat_patches ? "true" : "false");
    json_number(file, args->experimental.opening);
    fputs("},\n", file);
    json_double_field(file, "seconds_read", seconds_read);
    json_u64_field(file, "shots", stats->shots);
    json_u64_field(file, "light_shots", stats->light_shots);
    json_u64_field(file, "rays", stats->rays);
    json_u64_field(file, "dynamic_rays", stats->dynamic_rays);
    json_u64_field(file, "filter_calls", experimental_stats->filter_calls);
    json_u64_field(file, "largest_process_rays", experimental_stats->largest_process_rays);
    json_u64_field(file, "link_bytes", experimental_stats->link_bytes);
    json_u64_field(file, "linked_shots", experimental_stats->linked_shots);
    json_u64_field(file, "form_factors", stats->form_factors);
    json_double_field(file, "residual", stats->residual);
    json_double_field(file, "seconds_build", stats->seconds_build);
    json_double_field(file, "seconds_bvh", stats->seconds_bvh);
    json_double_field(file, "seconds_visibility", stats->seconds_visibility);
    json_double_field(file, "seconds_form_factors", stats->seconds_form_factors);
    json_double_field(file, "seconds_bookkeeping", stats->seconds_bookkeeping);
    json_double_field(file, "seconds_total", stats->seconds_total);
    json_u64_field(file, "frames", stats->frames);
    json_u64_field(file, "receivers", stats->receivers);
    json_u64_field(file, "faces", stats->faces);
    json_u64_field(file, "threads", stats->threads);
    json_u64_field(file, "processes", args->experimental.distribution ? args->experimental.distribution->size : 1);
    processes_traffic traffic = processes_traffic_so_far();
    json_u64_field(file, "exchange_calls", traffic.calls);
    json_u64_field(file, "exchange_bytes", traffic.bytes);
    json_double_field(file, "seconds_exchange", traffic.seconds);
    fprintf(file, "  \"cancelled\": %s,\n  \"warnings\": [", stats->cancelled ? "true" : "false");
    for (uint32_t i = 0; i < animrad_scene_warning_count(scene); i++) {
        fputs(i ? ",\n    " : "\n    ", file);
        json_string(file, animrad_scene_warning(scene, i));
    }
    fputs(animrad_scene_warning_count(scene) ? "\n  ],\n  \"history\": [" : "],\n  \"history\": [", file);
    for (size_t i = 0; i < history_count; i++) {
        const animrad_shot_record *h = &history[i];
        fprintf(file, "%s{\"shooter\": %llu, \"frame\": ", i ? ",\n    " : "\n    ", (unsigned long long)h->shooter);
        if (h->frame == UINT32_MAX)
            fputs("null", file);
        else
            fprintf(file, "%u", h->frame);
        fputs(", \"seconds\": ", file);
        json_number(file, h->seconds);
        fputs(", \"residual\": ", file);
        json_number(file, h->residual);
        fputs(", \"relative\": ", file);
        json_number(file, h->relative);
        fputc('}', file);
    }
    fputs(history_count ? "\n  ]\n}\n" : "]\n}\n", file);
}

/* ---------------------------------------------------------------------------------------------
 * Output files and summary
 * ------------------------------------------------------------------------------------------- */

typedef struct output_context {
    const cli_arguments *args;
    animrad_scene *scene;
    const animrad_stats *stats;
    const animrad_experimental_stats *experimental_stats;
    const animrad_shot_record *history;
    size_t history_count;
    double seconds_read;
} output_context;

typedef int (*output_writer)(FILE *file, const output_context *context, char *error, size_t error_capacity);

static int results_writer(FILE *file, const output_context *context, char *error, size_t error_capacity)
{
    return write_results_data(file, context->scene, error, error_capacity);
}

static int stats_writer(FILE *file, const output_context *context, char *error, size_t error_capacity)
{
    write_stats_data(file, context->args, context->scene, context->stats, context->experimental_stats,
                     context->history, context->history_count, context->seconds_read);
    if (ferror(file)) {
        snprintf(error, error_capacity, "%s", strerror(errno));
        return 0;
    }
    return 1;
}

/* Writes one output file; a failed write leaves no partial file behind. */
static int write_output(const char *path, output_writer writer, const output_context *context)
{
    FILE *file = fopen(path, "wb");
    if (!file)
        return fail("cannot create '%s': %s", path, strerror(errno));
    char error[512] = "";
    int ok = writer(file, context, error, sizeof error);
    if (fclose(file) != 0 && ok) {
        snprintf(error, sizeof error, "%s", strerror(errno));
        ok = 0;
    }
    if (ok)
        return EXIT_SOLVED;
    remove(path);
    return fail("cannot write '%s': %s", path, error);
}

static void print_summary(const cli_arguments *args, const animrad_scene *scene, const animrad_stats *stats,
                          const animrad_experimental_stats *experimental_stats, double seconds_read)
{
    uint32_t meshes = animrad_scene_mesh_count(scene), static_meshes = 0;
    uint64_t triangles = 0;
    for (uint32_t m = 0; m < meshes; m++) {
        animrad_mesh_desc desc;
        animrad_mesh_info info;
        if (animrad_scene_get_mesh(scene, m, &desc) == ANIMRAD_OK)
            triangles += desc.triangle_count;
        if (animrad_scene_get_mesh_info(scene, m, &info) == ANIMRAD_OK && info.is_static)
            static_meshes++;
    }
    printf("scene      %s: %u frames, %u meshes (%u static), %llu triangles, %u faces, %u receivers, %u lights\n",
           args->scene_path, stats->frames, meshes, static_meshes, (unsigned long long)triangles, stats->faces,
           stats->receivers, animrad_scene_light_count(scene));
    printf("solve      %s, %llu shots + %llu light shots, residual %.4g\n",
           args->options.mode == ANIMRAD_MODE_PER_FRAME ? "per-frame" : "simultaneous",
           (unsigned long long)stats->shots, (unsigned long long)stats->light_shots, stats->residual);
    printf("rays       %llu (%llu reached dynamic geometry, %llu dynamic hits), %llu form factors\n",
           (unsigned long long)stats->rays, (unsigned long long)stats->dynamic_rays,
           (unsigned long long)experimental_stats->filter_calls, (unsigned long long)stats->form_factors);
    printf("links      %.1f MB kept, %llu shots took light from them\n", (double)experimental_stats->link_bytes / 1e6,
           (unsigned long long)experimental_stats->linked_shots);
    printf("seconds    read %.3f, build %.3f (BVHs %.3f), visibility %.3f, form factors %.3f, bookkeeping %.3f, "
           "total %.3f (%u threads, %u processes)\n",
           seconds_read, stats->seconds_build, stats->seconds_bvh, stats->seconds_visibility, stats->seconds_form_factors,
           stats->seconds_bookkeeping, stats->seconds_total, stats->threads,
           args->experimental.distribution ? args->experimental.distribution->size : 1);
    printf("rays/s     %.4g over the solve, %.4g in ray queries\n",
           stats->seconds_total > 0 ? (double)stats->rays / stats->seconds_total : 0.0,
           stats->seconds_visibility > 0 ? (double)stats->rays / stats->seconds_visibility : 0.0);
    uint32_t warnings = animrad_scene_warning_count(scene);
    printf("warnings   %u\n", warnings);
    for (uint32_t i = 0; i < warnings; i++)
        printf("  %s\n", animrad_scene_warning(scene, i));
}

/* Solves, then writes the outputs; the scene is read and destroyed by main. */
static int solve_and_report(const cli_arguments *args, animrad_scene *scene, double seconds_read)
{
    animrad_options options = args->options;
    progress_state progress = {0.0, 0};
    if (!args->quiet && isatty(fileno(stderr))) {
        options.progress = show_progress;
        options.progress_user_data = &progress;
    }
    animrad_result result = animrad_solve_experimental(scene, &options, &args->experimental);
    if (progress.printed)
        fputc('\n', stderr);
    if (result != ANIMRAD_OK)
        return fail("solve failed (%s): %s", animrad_result_string(result), animrad_scene_last_error(scene));

    animrad_stats stats = {.struct_size = sizeof stats};
    animrad_experimental_stats experimental_stats = {.struct_size = sizeof experimental_stats};
    result = animrad_get_stats(scene, &stats);
    if (result == ANIMRAD_OK)
        result = animrad_get_experimental_stats(scene, &experimental_stats);
    if (result != ANIMRAD_OK)
        return fail("cannot read statistics (%s): %s", animrad_result_string(result), animrad_scene_last_error(scene));
    output_context context = {args, scene, &stats, &experimental_stats, NULL, 0, seconds_read};
    if (!args->quiet)
        print_summary(args, scene, &stats, &experimental_stats, seconds_read);

    int status = EXIT_SOLVED;
    if (args->results_path)
        status = write_output(args->results_path, results_writer, &context);
    if (status == EXIT_SOLVED && args->stats_path) {
        animrad_shot_record *history = NULL;
        size_t count = 0;
        result = animrad_get_history(scene, NULL, 0, &count);
        if (result == ANIMRAD_OK && count > 0) {
            history = malloc(count * sizeof *history);
            if (!history)
                return fail("out of memory for the shot history");
            result = animrad_get_history(scene, history, count, &count);
        }
        if (result != ANIMRAD_OK)
            status = fail("cannot read the shot history (%s): %s", animrad_result_string(result),
                          animrad_scene_last_error(scene));
        else {
            context.history = history;
            context.history_count = count;
            status = write_output(args->stats_path, stats_writer, &context);
        }
        free(history);
    }
    return status;
}

int main(int argc, char **argv)
{
    if (!processes_start(&argc, &argv))
        return EXIT_ERROR;
    cli_arguments args;
    int status = parse_arguments(argc, argv, &args);
    if (status != EXIT_SOLVED)
        return processes_finish(status < 0 ? EXIT_SOLVED : status);
    args.experimental.distribution = processes_distribution();
    if (processes_rank() != 0) { /* the first process prints and writes for all */
        args.quiet = 1;
        args.results_path = args.stats_path = NULL;
    }

    double start = now_seconds();
    animrad_scene *scene = NULL;
    char message[1024];
    animrad_result result = animrad_scene_read_file(args.scene_path, &scene, message, sizeof message);
    if (result != ANIMRAD_OK)
        return processes_finish(fail("%s (%s)", message, animrad_result_string(result)));
    status = solve_and_report(&args, scene, now_seconds() - start);
    animrad_scene_destroy(scene);
    return processes_finish(status);
}
