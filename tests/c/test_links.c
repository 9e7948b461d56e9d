/* Links (docs/ALGORITHM.md §10b): a simultaneous solve keeps what each receiver takes from a patch
 * from the patch's first shot and makes its later shots from them without rays. That must change
 * time and memory only. The room of test_util.h (a crate, a box that moves and changes colour) with
 * a static panel under the ceiling that glows in frames 1 to 3 only: its first shot goes into
 * those frames, later ones (of the light the room sends back) into frame 0 too, where the moving
 * box hides it from part of the floor in some frames. With patches, the ambient term and
 * overshooting, solves with every link kept, with none, with a budget that holds only some
 * patches, and on 2 threads all give bitwise the same results and history, while kept links trace
 * fewer rays. */
#include <stdlib.h>

#include "animrad_experimental.h"
#include "test_util.h"

enum { WALL_FACES = 8, FRAMES = 4, SHOTS = 120 };

typedef struct links_run {
    animrad_scene *scene;
    animrad_stats stats;
    animrad_experimental_stats experimental;
} links_run;

/* The room with the panel (mesh 3), facing down at z = 2.5 over x, y in [0.5, 2.3]. */
static animrad_scene *room_with_panel(void)
{
    animrad_scene *scene = test_room_scene(WALL_FACES, FRAMES, TEST_OBJECT_MOVING, 0);
    const double origin[3] = {0.5, 0.5, 2.5}, edge_u[3] = {0, 1.8, 0}, edge_v[3] = {1.8, 0, 0};
    test_mesh panel = {0};
    test_mesh_add_grid(&panel, origin, edge_u, edge_v, 4, 0.5f, 0.0f);
    size_t values = 3 * (size_t)panel.face_count;
    float *emission = calloc(values * FRAMES, sizeof *emission);
    for (size_t k = values; k < values * FRAMES; k++)
        emission[k] = 3.0f;
    animrad_mesh_desc desc = test_mesh_desc(&panel, "panel");
    desc.emission = emission;
    desc.emission_per_frame = 1;
    CHECK(test_add_mesh(scene, &desc) == 3);
    free(emission);
    test_mesh_free(&panel);
    return scene;
}

static links_run solve(uint8_t no_links, uint64_t budget, uint32_t threads, animrad_mode mode)
{
    links_run run = {.scene = room_with_panel()};
    animrad_options options;
    animrad_options_init(&options);
    options.mode = mode;
    options.max_shots = SHOTS;
    options.threads = threads;
    options.ambient = 1;
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.overshoot = 1;
    experimental.no_links = no_links;
    experimental.link_budget = budget;
    test_solve_experimental(run.scene, &options, &experimental);
    run.stats.struct_size = sizeof run.stats;
    run.experimental.struct_size = sizeof run.experimental;
    CHECK_OK(animrad_get_stats(run.scene, &run.stats));
    CHECK_OK(animrad_get_experimental_stats(run.scene, &run.experimental));
    return run;
}

static void check_same(const links_run *a, const links_run *b)
{
    for (uint32_t f = 0; f < FRAMES; f++)
        test_check_frames_match(a->scene, f, b->scene, f, 0.0, 0.0);
    size_t count = 0;
    animrad_shot_record *history = test_history(a->scene, &count);
    size_t panel_shots = 0; /* its first into frames 1 to 3, the others into frame 0 too */
    for (size_t k = 0; k < count; k++)
        panel_shots += (uint32_t)(history[k].shooter >> 32) == 3;
    free(history);
    CHECK(panel_shots >= 2);
    CHECK(test_check_same_history(a->scene, b->scene) == a->stats.shots);
}

int main(void)
{
    links_run kept = solve(0, 0, 1, ANIMRAD_MODE_SIMULTANEOUS);
    links_run traced = solve(1, 0, 1, ANIMRAD_MODE_SIMULTANEOUS);
    printf("kept links: %llu rays, %llu bytes, %llu of %llu shots from links; every shot traced: %llu rays\n",
           (unsigned long long)kept.stats.rays, (unsigned long long)kept.experimental.link_bytes,
           (unsigned long long)kept.experimental.linked_shots, (unsigned long long)kept.stats.shots,
           (unsigned long long)traced.stats.rays);
    CHECK(kept.stats.shots == SHOTS);
    check_same(&kept, &traced);
    CHECK(kept.experimental.link_bytes > 0 && kept.experimental.linked_shots > 0);
    CHECK(2 * kept.stats.rays < traced.stats.rays);
    CHECK(traced.experimental.link_bytes == 0 && traced.experimental.linked_shots == 0);

    /* A third of the bytes: the first patches are kept, the rest traced every time. */
    uint64_t budget = kept.experimental.link_bytes / 3;
    links_run part = solve(0, budget, 1, ANIMRAD_MODE_SIMULTANEOUS);
    check_same(&kept, &part);
    CHECK(part.experimental.link_bytes <= budget && part.experimental.linked_shots > 0);
    CHECK(part.stats.rays > kept.stats.rays && part.stats.rays < traced.stats.rays);

    links_run two = solve(0, 0, 2, ANIMRAD_MODE_SIMULTANEOUS);
    check_same(&kept, &two);
    CHECK(two.experimental.link_bytes == kept.experimental.link_bytes);

    /* Per-frame mode solves each frame alone: nothing is shared between frames, so nothing kept. */
    links_run per_frame = solve(0, 0, 1, ANIMRAD_MODE_PER_FRAME);
    CHECK(per_frame.experimental.link_bytes == 0 && per_frame.experimental.linked_shots == 0);

    links_run *runs[] = {&kept, &traced, &part, &two, &per_frame};
    for (size_t i = 0; i < sizeof runs / sizeof *runs; i++)
        animrad_scene_destroy(runs[i]->scene);
    return test_finish("test_links");
}
