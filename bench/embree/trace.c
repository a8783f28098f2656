/* Embree 3 on the same triangles and rays as ours: the yardstick of bench/mesh_vs_embree.py.
 *
 *   trace TRIS.bin RAYS.bin [--threads 1,2] [--modes 1,16] [--reps 5] [--quality high|medium] [--dump T.bin]
 *
 * TRIS.bin: uint32 vertex count nv, uint32 triangle count nt, float32 xyz * nv (world space),
 * uint32 abc * nt. RAYS.bin: float32 ox oy oz dx dy dz per ray, traced over (0, inf).
 *
 * One scene with one triangle geometry, default scene flags, the build quality asked
 * (default HIGH: spatial splits, Embree's best tree for static scenes; MEDIUM is Embree's
 * default and Cycles'), built on Embree's own threads (all cores) and timed on its own.
 * Then, for every thread count T and mode, rays are split into T contiguous chunks (a
 * multiple of 16 each), one pthread per chunk: mode 1 calls rtcIntersect1 per ray, mode 16
 * rtcIntersect16 on consecutive groups of 16 rays (default intersect context). One untimed
 * pass, then --reps timed passes; only the traversal is timed (wall clock from the threads'
 * start to their join). Prints one JSON object: build_ms and, per (threads, mode), the
 * median and best seconds, Mrays/s of the median, hits (rays that hit anything) and the sum
 * of hit distances t (a checksum that does not depend on how triangles are numbered).
 * --dump writes every ray's hit distance (float32, inf for a miss) of the first mode's first
 * pass, to find the rays where the two tracers disagree.
 */
#include <embree3/rtcore.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void *read_file(const char *path, size_t *size) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        exit(1);
    }
    fseek(f, 0, SEEK_END);
    *size = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    /* 16 bytes of slack: Embree reads the last vertex with a 16-byte load. */
    char *buf = calloc(1, *size + 16);
    if (fread(buf, 1, *size, f) != *size) {
        fprintf(stderr, "%s: short read\n", path);
        exit(1);
    }
    fclose(f);
    return buf;
}

static void on_error(void *user, enum RTCError code, const char *msg) {
    (void)user;
    fprintf(stderr, "embree error %d: %s\n", (int)code, msg);
    exit(1);
}

typedef struct {
    RTCScene scene;
    const float *rays; /* 6 floats per ray */
    size_t begin, end;
    int mode;
    uint64_t hits;
    double t_sum;
    float *dump; /* per-ray t (indexed like the rays), or NULL */
} Job;

static void *trace_chunk(void *arg) {
    Job *job = arg;
    const float *r = job->rays;
    uint64_t hits = 0;
    double t_sum = 0.0;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (job->mode == 1) {
        for (size_t i = job->begin; i < job->end; i++) {
            const float *q = r + 6 * i;
            struct RTCRayHit rh;
            rh.ray.org_x = q[0], rh.ray.org_y = q[1], rh.ray.org_z = q[2];
            rh.ray.dir_x = q[3], rh.ray.dir_y = q[4], rh.ray.dir_z = q[5];
            rh.ray.tnear = 0.0f, rh.ray.tfar = INFINITY, rh.ray.time = 0.0f;
            rh.ray.mask = 0xffffffffu, rh.ray.id = 0, rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(job->scene, &ctx, &rh);
            int hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
            if (hit) {
                hits++;
                t_sum += rh.ray.tfar;
            }
            if (job->dump)
                job->dump[i] = hit ? rh.ray.tfar : INFINITY;
        }
    } else {
        for (size_t i0 = job->begin; i0 < job->end; i0 += 16) {
            struct RTCRayHit16 rh __attribute__((aligned(64)));
            int valid[16] __attribute__((aligned(64)));
            for (int k = 0; k < 16; k++) {
                size_t i = i0 + k;
                valid[k] = i < job->end ? -1 : 0;
                const float *q = r + 6 * (i < job->end ? i : job->begin);
                rh.ray.org_x[k] = q[0], rh.ray.org_y[k] = q[1], rh.ray.org_z[k] = q[2];
                rh.ray.dir_x[k] = q[3], rh.ray.dir_y[k] = q[4], rh.ray.dir_z[k] = q[5];
                rh.ray.tnear[k] = 0.0f, rh.ray.tfar[k] = INFINITY, rh.ray.time[k] = 0.0f;
                rh.ray.mask[k] = 0xffffffffu, rh.ray.id[k] = k, rh.ray.flags[k] = 0;
                rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, job->scene, &ctx, &rh);
            for (int k = 0; k < 16; k++) {
                int hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
                if (valid[k] && hit) {
                    hits++;
                    t_sum += rh.ray.tfar[k];
                }
                if (valid[k] && job->dump)
                    job->dump[i0 + k] = hit ? rh.ray.tfar[k] : INFINITY;
            }
        }
    }
    job->hits = hits;
    job->t_sum = t_sum;
    return NULL;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Comma-separated positive integers into `out` (at most `max`); returns how many. */
static int parse_list(const char *s, int *out, int max) {
    int n = 0;
    while (*s && n < max) {
        out[n++] = atoi(s);
        const char *c = strchr(s, ',');
        if (!c)
            break;
        s = c + 1;
    }
    return n;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s TRIS.bin RAYS.bin [--threads 1,2] [--modes 1,16] [--reps 5] [--quality high|medium]\n",
                argv[0]);
        return 2;
    }
    int threads[8] = {1, 2}, nthreads = 2, modes[4] = {1, 16}, nmodes = 2, reps = 5;
    enum RTCBuildQuality quality = RTC_BUILD_QUALITY_HIGH;
    const char *dump_path = NULL;
    for (int i = 3; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--threads"))
            nthreads = parse_list(argv[i + 1], threads, 8);
        else if (!strcmp(argv[i], "--modes"))
            nmodes = parse_list(argv[i + 1], modes, 4);
        else if (!strcmp(argv[i], "--reps"))
            reps = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--quality"))
            quality = !strcmp(argv[i + 1], "medium") ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_HIGH;
        else if (!strcmp(argv[i], "--dump"))
            dump_path = argv[i + 1];
        else {
            fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    for (int m = 0; m < nmodes; m++)
        if (modes[m] != 1 && modes[m] != 16) {
            fprintf(stderr, "modes are 1 and 16\n");
            return 2;
        }
    if (reps < 1)
        reps = 1;

    size_t tri_size, ray_size;
    uint32_t *tri_file = read_file(argv[1], &tri_size);
    uint32_t nv = tri_file[0], nt = tri_file[1];
    if (tri_size != 8 + 12 * (size_t)nv + 12 * (size_t)nt) {
        fprintf(stderr, "%s: size does not match %u vertices, %u triangles\n", argv[1], nv, nt);
        return 1;
    }
    const float *vertices = (const float *)(tri_file + 2);
    const uint32_t *indices = tri_file + 2 + 3 * (size_t)nv;
    const float *rays = read_file(argv[2], &ray_size);
    size_t n = ray_size / 24;

    RTCDevice device = rtcNewDevice(NULL);
    rtcSetDeviceErrorFunction(device, on_error, NULL);
    double t0 = now();
    RTCScene scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, quality);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, quality);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices, 0, 12, nv);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0, 12, nt);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    double build_ms = 1e3 * (now() - t0);

    /* Whether this build of Embree has 16-wide (AVX-512) packet kernels, or emulates them. */
    long native16 = (long)rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED);
    printf("{\"tracer\": \"embree %d.%d.%d\", \"quality\": \"%s\", \"native_ray16\": %ld, \"triangles\": %u, \"rays\": %zu, "
           "\"build_ms\": %.1f, \"runs\": [",
           RTC_VERSION_MAJOR, RTC_VERSION_MINOR, RTC_VERSION_PATCH, quality == RTC_BUILD_QUALITY_HIGH ? "high" : "medium", native16,
           nt, n, build_ms);
    double *secs = malloc(sizeof(double) * reps);
    float *dump = dump_path ? malloc(sizeof(float) * (n ? n : 1)) : NULL;
    for (int ti = 0; ti < nthreads; ti++) {
        int T = threads[ti] < 1 ? 1 : threads[ti];
        for (int mi = 0; mi < nmodes; mi++) {
            Job *jobs = calloc(T, sizeof(Job));
            pthread_t *tids = calloc(T, sizeof(pthread_t));
            size_t chunk = ((n + T - 1) / T + 15) / 16 * 16;
            for (int k = 0; k < T; k++) {
                size_t b = (size_t)k * chunk, e = b + chunk;
                jobs[k] = (Job){scene, rays, b < n ? b : n, e < n ? e : n, modes[mi], 0, 0.0, dump};
            }
            uint64_t hits = 0;
            double t_sum = 0.0;
            for (int rep = -1; rep < reps; rep++) {
                double s = now();
                for (int k = 0; k < T; k++)
                    pthread_create(&tids[k], NULL, trace_chunk, &jobs[k]);
                for (int k = 0; k < T; k++)
                    pthread_join(tids[k], NULL);
                double took = now() - s;
                if (rep >= 0)
                    secs[rep] = took;
                if (dump) {
                    FILE *f = fopen(dump_path, "wb");
                    if (!f || fwrite(dump, sizeof(float), n, f) != n) {
                        perror(dump_path);
                        return 1;
                    }
                    fclose(f);
                    free(dump);
                    dump = NULL;
                    for (int k = 0; k < T; k++)
                        jobs[k].dump = NULL;
                }
                hits = 0, t_sum = 0.0;
                for (int k = 0; k < T; k++)
                    hits += jobs[k].hits, t_sum += jobs[k].t_sum;
            }
            qsort(secs, reps, sizeof(double), cmp_double);
            double median = reps % 2 ? secs[reps / 2] : 0.5 * (secs[reps / 2 - 1] + secs[reps / 2]);
            printf("%s{\"threads\": %d, \"mode\": %d, \"seconds\": %.6f, \"best_seconds\": %.6f, \"mrays_per_s\": %.3f, "
                   "\"hits\": %llu, \"t_sum\": %.6f}",
                   ti || mi ? ", " : "", T, modes[mi], median, secs[0], n / median / 1e6, (unsigned long long)hits, t_sum);
            fflush(stdout);
            free(jobs);
            free(tids);
        }
    }
    printf("]}\n");
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
    return 0;
}
