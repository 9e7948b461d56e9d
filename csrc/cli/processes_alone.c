/* animrad without MPI: one process, no exchanges (processes.h). */
#include "processes.h"

int processes_start(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    return 1;
}

const animrad_distribution *processes_distribution(void)
{
    return NULL;
}

uint32_t processes_rank(void)
{
    return 0;
}

processes_traffic processes_traffic_so_far(void)
{
    return (processes_traffic){0, 0, 0.0};
}

int processes_finish(int status)
{
    return status;
}
