/*
 * bench_render_threads.c — the render's thread scaling: the same render
 * (tests/c/render_scene.h: a Lambertian ground and cube under a smooth
 * sky, 320 x 180, 16 samples, 4 bounces) on a 1-thread and a 2-thread
 * device in one run, alternating, the best of REPEATS each.
 *
 * Prints per thread count: render_s (the render's own time, start to end,
 * from sunlit_render_get_stats), call_s (the whole call as a client sees
 * it: create + run + read the combined pass), cpu_s and cores_used (CPU
 * time over call_s: below the thread count when the machine is shared,
 * which caps the scaling), rays/s, the CPU time of each thread of one
 * more 2-thread render (the split of the work) with cpu_split_bound, the
 * scaling that split allows if every thread had a core (an upper bound),
 * process_scaling_bound (below), and last the line
 * thread_scaling=<render_s(1) / render_s(2)> (goal >= 1.8 on 2 cores).
 *
 * process_scaling_bound is what the machine gives work of this kind that
 * shares nothing: the same 1-thread render run by this process and by a
 * forked neighbour process at the same moment, 2 x render_s(1 alone) /
 * the slower of the two. Two processes share no memory, lock or cache
 * line, so what they lose against one alone is the machine's (shared
 * caches, memory bandwidth, clock speed with both cores busy); a thread
 * scaling close to this bound is all the code can get here.
 * Usage: bench_render_threads [REPEATS] (default 3).
 */
#include "sunlit.h"

#include "bench_util.h"
#include "../tests/c/render_scene.h"

#include <string.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

/* CPU seconds of each of this process's threads (Linux: /proc/self/task),
 * up to `capacity`, with their thread ids; returns how many. Shows whether
 * a render's work was split over its threads, whatever cores the machine
 * could give them. */
static int thread_cpu(long *ids, double *seconds, int capacity)
{
    DIR *dir = opendir("/proc/self/task");
    if (!dir)
        return 0;
    int n = 0;
    long ticks = sysconf(_SC_CLK_TCK);
    struct dirent *e;
    while ((e = readdir(dir)) && n < capacity) {
        if (e->d_name[0] == '.')
            continue;
        char path[300];
        snprintf(path, sizeof path, "/proc/self/task/%s/stat", e->d_name);
        FILE *f = fopen(path, "r");
        if (!f)
            continue;
        char line[1024];
        if (fgets(line, sizeof line, f)) {
            /* utime and stime are fields 14 and 15, after the ")" of the
             * name (which may hold spaces). */
            char *p = strrchr(line, ')');
            unsigned long utime = 0, stime = 0;
            if (p && sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu",
                            &utime, &stime) == 2) {
                ids[n] = atol(e->d_name);
                seconds[n] = (double)(utime + stime) / (double)ticks;
                ++n;
            }
        }
        fclose(f);
    }
    closedir(dir);
    return n;
}

/* CPU seconds this process has used (all threads): with render_s it shows
 * how many cores the render really had, which on a shared machine can be
 * fewer than its threads. */
static double cpu_seconds(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
           1e-6 * u.ru_stime.tv_usec;
}

static void ok(sunlit_status status, const char *what)
{
    if (status != SUNLIT_OK) {
        fprintf(stderr, "bench_render_threads: %s: %s: %s\n", what, sunlit_status_name(status),
                sunlit_last_error());
        exit(1);
    }
}

typedef struct figures {
    double render_s, call_s, cpu_s, rays_per_second;
    int64_t rays;
} figures;

static figures run_once(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params params;
    sunlit_render_params_init(&params);
    params.width = 320;
    params.height = 180;
    params.samples = 16;
    params.samples_per_pass = 4;
    params.max_bounces = 4;
    float *pixels = malloc(sizeof(float) * 4 * 320 * 180);
    double t0 = bench_now(), c0 = cpu_seconds();
    sunlit_render *render = NULL;
    ok(sunlit_render_create(scene, &camera, &params, &render), "create");
    ok(sunlit_render_run(render), "run");
    ok(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, pixels, 4, 0, 0), "read");
    double t1 = bench_now(), c1 = cpu_seconds();
    sunlit_render_stats stats;
    sunlit_render_stats_init(&stats);
    ok(sunlit_render_get_stats(render, &stats), "stats");
    sunlit_render_destroy(render);
    free(pixels);
    figures f = {stats.elapsed_s, t1 - t0, c1 - c0, stats.rays_per_second,
                 stats.intersection_rays + stats.occlusion_rays};
    return f;
}

/* The neighbour process of process_scaling_bound: its own 1-thread device
 * and scene; for each 'r' read from `commands` one render, its render_s
 * written to `replies`; ends at end of file. Forked before the parent made
 * any thread, so it starts from a single-threaded copy. */
static void neighbour(int commands, int replies)
{
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = 1;
    sunlit_device *device = NULL;
    sunlit_scene *scene = NULL;
    ok(sunlit_device_create(&dp, &device), "neighbour device");
    ok(render_scene_create(device, &scene), "neighbour scene");
    run_once(scene); /* warm-up, as the parent's */
    char command;
    while (read(commands, &command, 1) == 1) {
        double seconds = run_once(scene).render_s;
        if (write(replies, &seconds, sizeof seconds) != (ssize_t)sizeof seconds)
            break;
    }
    sunlit_scene_destroy(scene);
    sunlit_device_destroy(device);
    _exit(0);
}

int main(int argc, char **argv)
{
    int repeats = argc > 1 ? atoi(argv[1]) : 3;
    if (repeats < 1)
        repeats = 1;
    /* Fork first, while this process has one thread. */
    int to_neighbour[2], from_neighbour[2];
    if (pipe(to_neighbour) != 0 || pipe(from_neighbour) != 0) {
        perror("bench_render_threads: pipe");
        return 1;
    }
    pid_t neighbour_pid = fork();
    if (neighbour_pid < 0) {
        perror("bench_render_threads: fork");
        return 1;
    }
    if (neighbour_pid == 0) {
        close(to_neighbour[1]);
        close(from_neighbour[0]);
        neighbour(to_neighbour[0], from_neighbour[1]);
    }
    close(to_neighbour[0]);
    close(from_neighbour[1]);
    figures best[2];
    const int threads[2] = {1, 2};
    sunlit_device *devices[2];
    sunlit_scene *scenes[2];
    for (int k = 0; k < 2; ++k) {
        sunlit_device_params dp;
        sunlit_device_params_init(&dp);
        dp.thread_count = threads[k];
        ok(sunlit_device_create(&dp, &devices[k]), "device");
        ok(render_scene_create(devices[k], &scenes[k]), "scene");
        run_once(scenes[k]); /* warm-up: page in the film, Embree's first use */
    }
    /* The three alternate, so a change in the machine's load between them
     * falls on all: 1 thread, 2 threads, and 1 thread here while the
     * neighbour renders the same on the other core. */
    double best_pair = 0.0;
    for (int r = 0; r < repeats; ++r) {
        for (int k = 0; k < 2; ++k) {
            figures f = run_once(scenes[k]);
            if (r == 0 || f.render_s < best[k].render_s)
                best[k] = f;
        }
        /* The neighbour starts on reading the byte; this process starts
         * at once, so the two renders overlap but for a pipe's latency. */
        double theirs = 0.0;
        if (write(to_neighbour[1], "r", 1) != 1) {
            perror("bench_render_threads: neighbour");
            return 1;
        }
        double mine = run_once(scenes[0]).render_s;
        if (read(from_neighbour[0], &theirs, sizeof theirs) != (ssize_t)sizeof theirs) {
            fprintf(stderr, "bench_render_threads: the neighbour process stopped\n");
            return 1;
        }
        double slower = mine > theirs ? mine : theirs;
        if (r == 0 || slower < best_pair)
            best_pair = slower;
    }
    close(to_neighbour[1]); /* end of file: the neighbour ends */
    waitpid(neighbour_pid, NULL, 0);
    /* One more 2-thread render with each thread's CPU time taken before
     * and after: the split of the work between the pool's worker and the
     * render's own thread (a task thread, gone when the render ends: its
     * share is the process's total less the live threads'). */
    enum { MAX_THREADS = 64 };
    long ids0[MAX_THREADS], ids1[MAX_THREADS];
    double cpu0[MAX_THREADS], cpu1[MAX_THREADS];
    int n0 = thread_cpu(ids0, cpu0, MAX_THREADS);
    double total0 = cpu_seconds();
    run_once(scenes[1]);
    double total = cpu_seconds() - total0;
    int n1 = thread_cpu(ids1, cpu1, MAX_THREADS);
    double live = 0.0, worker = 0.0;
    for (int i = 0; i < n1; ++i) {
        double before = 0.0;
        for (int j = 0; j < n0; ++j)
            if (ids0[j] == ids1[i])
                before = cpu0[j];
        double d = cpu1[i] - before;
        live += d;
        if (d > worker)
            worker = d;
    }
    double render_thread = total - live;
    printf("threads=2 work split: pool worker %.2f s, render thread %.2f s, of %.2f s CPU\n",
           worker, render_thread, total);
    for (int k = 0; k < 2; ++k) {
        printf("threads=%d render_s=%.4f call_s=%.4f cpu_s=%.4f cores_used=%.2f rays=%lld "
               "rays_per_s=%.4g\n",
               threads[k], best[k].render_s, best[k].call_s, best[k].cpu_s,
               best[k].cpu_s / best[k].call_s, (long long)best[k].rays,
               best[k].rays_per_second);
        sunlit_scene_destroy(scenes[k]);
        sunlit_device_destroy(devices[k]);
    }
    /* The scaling the split allows if each thread had a core of its own:
     * one thread's CPU time over the busier thread's. An upper bound (time
     * a thread waits at a pass's end costs no CPU), printed because on a
     * shared machine thread_scaling measures the machine. */
    double busier = worker > render_thread ? worker : render_thread;
    printf("cpu_split_bound=%.3f\n", busier > 0.0 ? best[0].cpu_s / busier : 0.0);
    printf("pair of 1-thread processes: slower render_s=%.4f (1 thread alone %.4f)\n", best_pair,
           best[0].render_s);
    printf("process_scaling_bound=%.3f\n", 2.0 * best[0].render_s / best_pair);
    printf("thread_scaling=%.3f\n", best[0].render_s / best[1].render_s);
    return 0;
}
