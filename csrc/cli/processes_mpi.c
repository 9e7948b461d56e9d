/*
 * animrad as an MPI job (processes.h): the library's exchanges are MPI_Allgatherv, MPI_Bcast and
 * MPI_Gatherv on MPI_COMM_WORLD. MPI's default error handler ends the whole job on a failed call,
 * which is what a solve split over processes needs: none of them can go on alone.
 */
#include <limits.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

#include "processes.h"

static animrad_distribution distribution;
static int *counts, *displacements;
static processes_traffic traffic;

/* Parts are counted in doubles as MPI's int counts: a part over INT_MAX doubles (16 GiB) ends the job. */
static void set_parts(const size_t *part_first)
{
    for (uint32_t k = 0; k < distribution.size; k++) {
        if (part_first[k + 1] > INT_MAX) {
            fprintf(stderr, "animrad: an exchange of %zu doubles is more than MPI's int counts hold\n",
                    part_first[k + 1]);
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
        counts[k] = (int)(part_first[k + 1] - part_first[k]);
        displacements[k] = (int)part_first[k];
    }
}

static void allgather(void *user_data, double *data, const size_t *part_first)
{
    (void)user_data;
    set_parts(part_first);
    double start = MPI_Wtime();
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, data, counts, displacements, MPI_DOUBLE, MPI_COMM_WORLD);
    traffic.seconds += MPI_Wtime() - start;
    traffic.calls++;
    traffic.bytes += part_first[distribution.size] * sizeof *data;
}

static void broadcast(void *user_data, void *data, size_t bytes, uint32_t root)
{
    (void)user_data;
    double start = MPI_Wtime();
    for (size_t done = 0; done < bytes;) {
        size_t piece = bytes - done < INT_MAX ? bytes - done : INT_MAX;
        MPI_Bcast((char *)data + done, (int)piece, MPI_BYTE, (int)root, MPI_COMM_WORLD);
        done += piece;
    }
    traffic.seconds += MPI_Wtime() - start;
    traffic.calls++;
    traffic.bytes += bytes;
}

static void gather(void *user_data, const double *part, size_t count, double *all, const size_t *part_first,
                   uint32_t root)
{
    (void)user_data;
    set_parts(part_first);
    double start = MPI_Wtime();
    MPI_Gatherv(part, (int)count, MPI_DOUBLE, all, counts, displacements, MPI_DOUBLE, (int)root, MPI_COMM_WORLD);
    traffic.seconds += MPI_Wtime() - start;
    traffic.calls++;
    traffic.bytes += part_first[distribution.size] * sizeof *part;
}

int processes_start(int *argc, char ***argv)
{
    int rank = 0, size = 1;
    if (MPI_Init(argc, argv) != MPI_SUCCESS) {
        fprintf(stderr, "animrad: MPI_Init failed\n");
        return 0;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    counts = calloc((size_t)size, sizeof *counts);
    displacements = calloc((size_t)size, sizeof *displacements);
    if (!counts || !displacements) {
        fprintf(stderr, "animrad: out of memory for %d processes\n", size);
        return 0;
    }
    distribution = (animrad_distribution){.rank = (uint32_t)rank, .size = (uint32_t)size, .allgather = allgather,
                                          .broadcast = broadcast, .gather = gather};
    return 1;
}

const animrad_distribution *processes_distribution(void)
{
    return distribution.size > 1 ? &distribution : NULL;
}

uint32_t processes_rank(void)
{
    return distribution.rank;
}

processes_traffic processes_traffic_so_far(void)
{
    return traffic;
}

int processes_finish(int status)
{
    free(counts);
    free(displacements);
    MPI_Finalize();
    return status;
}
