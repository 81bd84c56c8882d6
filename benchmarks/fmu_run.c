/* A minimal FMI 2.0 co-simulation master for benchmarks/bench_ffi.py (issue 16): loads the
 * navigation FMU's binary with dlopen, feeds it the paper's Table 2 angles at a 1 ms
 * communication step for 60 s, reads all 31 real outputs after every step (as a recording
 * importer does) and prints the wall time of the loop in seconds and the last r_i_m.
 * Usage: fmu_run EXTRACTED_FMU_DIR */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef void *(*Instantiate)(const char *, int, const char *, const char *, const void *, int, int);
typedef int (*Component)(void *);
typedef int (*Setup)(void *, int, double, double, int, double);
typedef int (*SetReal)(void *, const unsigned *, size_t, const double *);
typedef int (*GetReal)(void *, const unsigned *, size_t, double *);
typedef int (*DoStep)(void *, double, double, int);
typedef void (*Free)(void *);

static void logger(void *env, const char *name, int status, const char *category, const char *format, ...) {
    (void)env;
    (void)category;
    fprintf(stderr, "%s [%d]: %s\n", name, status, format);
}

struct Callbacks {
    void *logger, *allocate, *free, *step_finished, *environment;
};

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: fmu_run FMU_DIR GUID\n");
        return 2;
    }
    char path[4096], resources[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/strapdown_navigation.so", argv[1]);
    snprintf(resources, sizeof resources, "file://%s/resources", argv[1]);
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 1;
    }
    Instantiate instantiate = (Instantiate)dlsym(library, "fmi2Instantiate");
    Setup setup = (Setup)dlsym(library, "fmi2SetupExperiment");
    Component enter = (Component)dlsym(library, "fmi2EnterInitializationMode");
    Component exit_init = (Component)dlsym(library, "fmi2ExitInitializationMode");
    SetReal set_real = (SetReal)dlsym(library, "fmi2SetReal");
    GetReal get_real = (GetReal)dlsym(library, "fmi2GetReal");
    DoStep do_step = (DoStep)dlsym(library, "fmi2DoStep");
    Component terminate = (Component)dlsym(library, "fmi2Terminate");
    Free free_instance = (Free)dlsym(library, "fmi2FreeInstance");
    struct Callbacks callbacks = {(void *)logger, NULL, NULL, NULL, NULL};
    void *fmu = instantiate("navigation", 1, argv[2], resources, &callbacks, 0, 0);
    if (fmu == NULL || setup(fmu, 0, 0.0, 0.0, 0, 0.0) || enter(fmu) || exit_init(fmu)) {
        fprintf(stderr, "initialization failed\n");
        return 1;
    }
    unsigned inputs[6] = {1000, 1001, 1002, 1003, 1004, 1005};
    unsigned outputs[31];
    for (unsigned k = 0; k < 31; ++k) {
        outputs[k] = 2000 + k;
    }
    double values[31];
    struct timespec start, end;
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (int i = 0; i < 60000; ++i) {
        double t = i * 1e-3;
        double angles[6] = {0.1 * sin(0.8 * t), 0.07 * sin(t),       0.13 * sin(0.2 * t),
                            0.05 * sin(2.0 * t), 0.1 * sin(1.1 * t), sin(0.6 * t)};
        if (set_real(fmu, inputs, 6, angles) || do_step(fmu, t, 1e-3, 1) ||
            get_real(fmu, outputs, 31, values)) {
            fprintf(stderr, "step %d failed\n", i);
            return 1;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &end);
    double seconds = (end.tv_sec - start.tv_sec) + 1e-9 * (end.tv_nsec - start.tv_nsec);
    printf("%.6f %.17g %.17g %.17g %.17g\n", seconds, values[0], values[7], values[8], values[9]);
    terminate(fmu);
    free_instance(fmu);
    dlclose(library);
    return 0;
}
