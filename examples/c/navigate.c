/* navigate: the strapdown navigation computer from C (issue 16; docs/embedding.md).
 *
 * Reads one sample per line from standard input - t_s and six values, decimal or hex floats:
 * the angles beta_x beta_y beta_z phi_x phi_y phi_z (rad), or with input=1 the rates
 * omega_x omega_y omega_z (rad/s) w_x w_y w_z (m/s^2), or with input=2 the increments
 * dtheta_x dtheta_y dtheta_z (rad) dv_x dv_y dv_z (m/s) over the interval ending at t_s (the
 * first row only serves as the previous sample: no state for it) - and writes one line per state to
 * standard output: the 31 doubles of StrapdownState in hex (%a, exact) and the flags.
 * Parameters are given as name=value arguments (the names of strapdown_params_set, e.g.
 * level=2 sample_interval_s=0x1.0624dd2f1a9fcp-10 initial_velocity_given=1).
 *
 * Build: gcc -O2 -I crates/strapdown-ffi/include examples/c/navigate.c \
 *            target/release/libstrapdown.a -lm -lpthread -ldl -o navigate
 * Exit codes: 0 success, 2 bad input (a message on stderr), 1 a numerical stop.
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "strapdown.h"

static void print_state(const StrapdownState *state) {
    const double *columns = &state->t_s; /* the doubles are contiguous, in row order */
    for (size_t i = 0; i < offsetof(StrapdownState, flags) / sizeof(double); ++i) {
        printf("%a ", columns[i]);
    }
    printf("%u\n", (unsigned)state->flags);
}

static int fail(const char *what, StrapdownStatus status) {
    fprintf(stderr, "navigate: %s: %s\n", what, strapdown_last_error_message());
    return status == STRAPDOWN_ERROR_NUMERICAL ? 1 : 2;
}

int main(int argc, char **argv) {
    StrapdownParams params;
    strapdown_params_default(&params);
    for (int i = 1; i < argc; ++i) {
        char name[128];
        const char *equals = strchr(argv[i], '=');
        if (equals == NULL || (size_t)(equals - argv[i]) >= sizeof name) {
            fprintf(stderr, "navigate: argument %d must be name=value, got \"%s\"\n", i, argv[i]);
            return 2;
        }
        memcpy(name, argv[i], (size_t)(equals - argv[i]));
        name[equals - argv[i]] = '\0';
        char *end = NULL;
        double value = strtod(equals + 1, &end);
        if (end == equals + 1 || *end != '\0') {
            fprintf(stderr, "navigate: %s must be a number, got \"%s\"\n", name, equals + 1);
            return 2;
        }
        StrapdownStatus status = strapdown_params_set(&params, name, value);
        if (status != STRAPDOWN_OK) {
            return fail("parameters", status);
        }
    }
    StrapdownComputer *computer = NULL;
    StrapdownStatus status = strapdown_create(&params, &computer);
    if (status != STRAPDOWN_OK) {
        return fail("create", status);
    }
    unsigned input = params.input;
    StrapdownState state;
    double t_s, first[3], second[3];
    long line = 0;
    int code = 0;
    int read;
    while ((read = scanf("%lf %lf %lf %lf %lf %lf %lf", &t_s, &first[0], &first[1], &first[2],
                         &second[0], &second[1], &second[2])) == 7) {
        ++line;
        int ready = 1;
        if (input == STRAPDOWN_INPUT_RATES) {
            status = strapdown_step_rates(computer, t_s, first, second, &state);
        } else if (input == STRAPDOWN_INPUT_INCREMENTS) {
            status = strapdown_step_increments(computer, t_s, first, second, &state, &ready);
        } else {
            status = strapdown_step_angles(computer, t_s, first, second, &state, &ready);
        }
        if (status != STRAPDOWN_OK) {
            char where[64];
            snprintf(where, sizeof where, "line %ld", line);
            code = fail(where, status);
            break;
        }
        if (ready) {
            print_state(&state);
        }
    }
    if (code == 0 && read != EOF) {
        fprintf(stderr, "navigate: line %ld: expected 7 numbers\n", line + 1);
        code = 2;
    }
    if (code == 0) {
        size_t capacity = strapdown_latency_samples(computer);
        StrapdownState *tail = malloc((capacity > 0 ? capacity : 1) * sizeof *tail);
        size_t written = 0;
        status = tail == NULL ? STRAPDOWN_ERROR_INTERNAL
                              : strapdown_finish(computer, tail, capacity, &written);
        if (status != STRAPDOWN_OK) {
            code = fail("finish", status);
        }
        for (size_t i = 0; i < written; ++i) {
            print_state(&tail[i]);
        }
        free(tail);
    }
    strapdown_destroy(computer);
    return code;
}
