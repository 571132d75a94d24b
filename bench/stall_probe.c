/* The machine's ceiling for a 1 kHz loop, without Python or ROS: clock_nanosleep to absolute
 * deadlines (optionally at SCHED_FIFO), counting periods whose wake-up error reaches 0.5 ms.
 * bench/hal.py compiles and runs it beside the HAL loop, so both are measured in one run.
 * usage: stall_probe <seconds> <fifo priority, 0 = normal> <period us>
 * prints: <periods> <on time> <p99 error ns> <max error ns> */
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static int cmp(const void *a, const void *b) {
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s <seconds> <priority> <period_us>\n", argv[0]);
        return 2;
    }
    double seconds = atof(argv[1]);
    int priority = atoi(argv[2]);
    long period = atol(argv[3]) * 1000L;
    if (seconds <= 0 || period <= 0) {
        fprintf(stderr, "seconds and period_us must be > 0\n");
        return 2;
    }
    if (priority > 0) {
        struct sched_param p = {priority};
        if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) perror("sched_setscheduler");
    }
    long n = (long)(seconds * 1e9 / period);
    long *err = malloc(sizeof(long) * n);
    long on_time = 0;
    struct timespec dl, now;
    clock_gettime(CLOCK_MONOTONIC, &dl);
    for (long i = 0; i < n; i++) {
        dl.tv_nsec += period;
        while (dl.tv_nsec >= 1000000000L) {
            dl.tv_nsec -= 1000000000L;
            dl.tv_sec++;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, NULL);
        clock_gettime(CLOCK_MONOTONIC, &now);
        err[i] = (now.tv_sec - dl.tv_sec) * 1000000000L + (now.tv_nsec - dl.tv_nsec);
        if (err[i] < 500000L) on_time++;
    }
    qsort(err, n, sizeof(long), cmp);
    printf("%ld %ld %ld %ld\n", n, on_time, err[(long)(0.99 * (n - 1))], err[n - 1]);
    free(err);
    return 0;
}
