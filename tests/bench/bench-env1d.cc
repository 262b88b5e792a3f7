// bench-env1d.cc — lookups per second, in one run (issue 6):
//  - the plain bilinear environment() of one probe (pseq_env_volume_environment),
//  - reprojected environment1D over the whole volume, with the shading points
//    moving slowly along the path (as a renderer visits them) and at random,
//  - OpenImageIO's TextureSystem::environment on that probe written as a
//    latlong EXR, with matching filtering (bilinear, no MIP map, one sample).
// Times are CPU time of this process (the machine may be shared); medians of
// five runs. Usage: bench-env1d [PROBES [WIDTHxHEIGHT]] (default 96 512x256).
#include <Imath/ImathVec.h> // before texture.h, which otherwise declares a placeholder V3f
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

extern "C" {
#include "render/pseq_env.h"
#include "pseq_mapping.h"
#include "synth.h"
}

using namespace OIIO;

static double cpu_now()
{
    timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

int main(int argc, char **argv)
{
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = argc > 1 ? (uint32_t)atoi(argv[1]) : 96;
    c.width = 512, c.height = 256;
    if (argc > 2 && sscanf(argv[2], "%ux%u", &c.width, &c.height) != 2)
        return 2;
    c.pixel_type = PSEQ_PIXEL_HALF;
    c.z_first = -0.35, c.z_last = 0.35;
    const char *tmpdir = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    std::string dir = std::string(tmpdir) + "/pseq-bench-env1d-" + std::to_string(getpid());
    std::string vol = dir + "/volume.pseq", exr = dir + "/probe.exr";
    if (mkdir(dir.c_str(), 0700)) {
        perror(dir.c_str());
        return 1;
    }
    // a smooth, varied light with a few bright spots, per slice
    size_t texels = (size_t)c.width * c.height;
    std::vector<float> px(texels * 3 * c.count);
    for (uint32_t k = 0; k < c.count; k++)
        for (uint32_t y = 0; y < c.height; y++)
            for (uint32_t x = 0; x < c.width; x++) {
                double d[3];
                pseq_mapping_direction(c.mapping, (x + 0.5) / c.width, (y + 0.5) / c.height, d);
                float *p = &px[3 * (k * texels + (size_t)y * c.width + x)];
                double zk = synth_probe_z(&c, k);
                for (int i = 0; i < 3; i++)
                    p[i] = (float)(1 + 0.5 * std::sin(7 * d[0] + 3 * d[1] + 20 * zk + i) +
                                   (d[1] > 0.95 ? 50 : 0));
            }
    if (synth_write_pixels(vol.c_str(), &c, px.data()) != PSEQ_OK) {
        fprintf(stderr, "bench-env1d: cannot write %s\n", vol.c_str());
        return 1;
    }
    {   // slice 0 as a latlong environment for OpenImageIO, our pixel centres
        auto out = ImageOutput::create(exr);
        ImageSpec spec((int)c.width, (int)c.height, 3, TypeDesc::HALF);
        spec.attribute("textureformat", "LatLong Environment");
        spec.attribute("oiio:updirection", "y");
        spec.attribute("wrapmodes", "periodic,clamp");
        if (!out || !out->open(exr, spec) || !out->write_image(TypeDesc::FLOAT, px.data()) || !out->close()) {
            fprintf(stderr, "bench-env1d: cannot write %s\n", exr.c_str());
            return 1;
        }
    }
    pseq_env_volume_t *v = nullptr;
    if (pseq_env_volume_open(&v, vol.c_str(), 0, 0)) {
        fprintf(stderr, "bench-env1d: %s\n", pseq_env_volume_message(v));
        return 1;
    }
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    pseq_env1d_t *e = nullptr;
    char msg[256];
    pseq_env1d_create(&e, v, &cfg, msg);
    const size_t n = 1 << 20;
    std::vector<double> dirs(3 * n), coherent(3 * n), scattered(3 * n);
    uint64_t seed = 42;
    for (size_t i = 0; i < n; i++) {
        double z = 2 * synth_uniform(&seed) - 1, a = 2 * M_PI * synth_uniform(&seed), r = std::sqrt(1 - z * z);
        dirs[3 * i] = r * std::cos(a), dirs[3 * i + 1] = z, dirs[3 * i + 2] = r * std::sin(a);
        // a point sweeping the path slowly, 3 cm off the axis; and points anywhere within 5 cm
        coherent[3 * i] = 0.03, coherent[3 * i + 1] = -0.01, coherent[3 * i + 2] = -0.3 + 0.6 * i / n;
        scattered[3 * i] = 0.1 * (synth_uniform(&seed) - 0.5), scattered[3 * i + 1] = 0.1 * (synth_uniform(&seed) - 0.5);
        scattered[3 * i + 2] = 0.6 * (synth_uniform(&seed) - 0.5);
    }
    TextureSystem *ts = TextureSystem::create(false);
    ts->attribute("autotile", 0);
    ts->attribute("max_memory_MB", 1024.0f);
    TextureOpt opt;
    opt.interpmode = TextureOpt::InterpBilinear;
    opt.mipmode = TextureOpt::MipModeNoMIP;
    ustring name(exr);
    TextureSystem::TextureHandle *th = ts->get_texture_handle(name);
    TextureSystem::Perthread *pt = ts->get_perthread_info();
    Imath::V3f zero(0, 0, 0);
    // agreement with OpenImageIO (same filtering, same orientation), away from
    // the poles and the seam (OpenImageIO clamps there, we wrap) and from the
    // bright cap's edge (a step, where any filter difference is large)
    std::vector<double> diffs;
    for (size_t i = 0; i < 20000; i++) {
        float a[3], b[3];
        pseq_env_volume_environment(v, 0, &dirs[3 * i], a);
        Imath::V3f R((float)dirs[3 * i], (float)dirs[3 * i + 1], (float)dirs[3 * i + 2]);
        if (!ts->environment(th, pt, opt, R, zero, zero, 3, b)) {
            fprintf(stderr, "bench-env1d: OpenImageIO: %s\n", ts->geterror().c_str());
            return 1;
        }
        if (std::fabs(dirs[3 * i + 1]) < 0.9 && dirs[3 * i + 2] > -0.95)
            diffs.push_back(std::fabs(a[1] - b[1]) / (std::fabs(b[1]) + 1e-3));
    }
    std::sort(diffs.begin(), diffs.end());
    pseq_env1d_config_t ncfg = PSEQ_ENV1D_CONFIG;
    ncfg.mode = PSEQ_ENV_NEAREST;
    pseq_env1d_t *en = nullptr;
    pseq_env1d_create(&en, v, &ncfg, msg);
    std::vector<float> out(3 * n);
    // the memory system's limit for random points: independent random reads
    // of cache lines over a buffer as large as the volume (the most misses
    // the core overlaps), and a dependent chase (one miss at a time)
    size_t lines = pseq_env_volume_pixel_bytes(v) / 64;
    std::vector<uint64_t> buf(lines * 8), idx(n);
    // the chase follows one cycle through every line (Sattolo's shuffle): a
    // random mapping would close a short cycle that fits in the cache
    std::vector<uint64_t> order(lines);
    for (size_t i = 0; i < lines; i++)
        order[i] = i;
    for (size_t i = lines - 1; i > 0; i--)
        std::swap(order[i], order[(size_t)(synth_uniform(&seed) * i) % i]);
    for (size_t i = 0; i < lines; i++)
        buf[8 * order[i]] = order[(i + 1) % lines];
    for (size_t i = 0; i < n; i++)
        idx[i] = (uint64_t)(synth_uniform(&seed) * lines) % lines;
    std::vector<double> t_batch_c, t_batch_s, t_near_s, t_indep, t_chase;
    std::vector<double> t_env, t_rep_c, t_rep_s, t_oiio;
    double sink = 0;
    for (int run = 0; run < 5; run++) {
        float rgb[3];
        double t0 = cpu_now();
        for (size_t i = 0; i < n; i++) {
            pseq_env_volume_environment(v, 0, &dirs[3 * i], rgb);
            sink += rgb[0];
        }
        double t1 = cpu_now();
        for (size_t i = 0; i < n; i++) {
            pseq_environment1d(e, &coherent[3 * i], &dirs[3 * i], rgb);
            sink += rgb[0];
        }
        double t2 = cpu_now();
        for (size_t i = 0; i < n; i++) {
            pseq_environment1d(e, &scattered[3 * i], &dirs[3 * i], rgb);
            sink += rgb[0];
        }
        double t3 = cpu_now();
        for (size_t i = 0; i < n; i++) {
            Imath::V3f R((float)dirs[3 * i], (float)dirs[3 * i + 1], (float)dirs[3 * i + 2]);
            ts->environment(th, pt, opt, R, zero, zero, 3, rgb);
            sink += rgb[0];
        }
        double t4 = cpu_now();
        t_env.push_back(t1 - t0), t_rep_c.push_back(t2 - t1), t_rep_s.push_back(t3 - t2), t_oiio.push_back(t4 - t3);
        pseq_environment1d_batch(e, n, coherent.data(), dirs.data(), out.data());
        double t5 = cpu_now();
        pseq_environment1d_batch(e, n, scattered.data(), dirs.data(), out.data());
        double t6 = cpu_now();
        for (size_t i = 0; i < n; i++) {
            pseq_environment1d(en, &scattered[3 * i], &dirs[3 * i], rgb);
            sink += rgb[0];
        }
        double t7 = cpu_now();
        uint64_t acc = 0;
        for (size_t i = 0; i < n; i++)
            acc += buf[8 * idx[i]];
        double t8 = cpu_now();
        uint64_t at = 0;
        for (size_t i = 0; i < n / 8; i++)
            at = buf[8 * at];
        double t9 = cpu_now();
        sink += out[0] + out[3 * n - 1] + (double)(acc + at);
        t_batch_c.push_back(t5 - t4), t_batch_s.push_back(t6 - t5), t_near_s.push_back(t7 - t6);
        t_indep.push_back(t8 - t7), t_chase.push_back((t9 - t8) * 8);
    }
    double env = n / median(t_env), rc = n / median(t_rep_c), rs = n / median(t_rep_s), oi = n / median(t_oiio);
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    printf("volume: %u probes %ux%u half (%.1f MB, mapped); %zu lookups, medians of 5 runs, CPU time\n", rec->count,
           rec->width, rec->height, pseq_env_volume_pixel_bytes(v) / 1e6, n);
    printf("  environment() one probe, bilinear      %7.2f M lookups/s   1.00\n", env / 1e6);
    printf("  environment1D reprojected, coherent P  %7.2f M lookups/s   %.2fx  (target >= 0.5x)\n", rc / 1e6,
           rc / env);
    printf("  environment1D reprojected, random P    %7.2f M lookups/s   %.2fx\n", rs / 1e6, rs / env);
    printf("  OpenImageIO TextureSystem::environment %7.2f M lookups/s   %.2fx  (bilinear, no MIP)\n", oi / 1e6,
           oi / env);
    printf("  environment1D coherent vs OpenImageIO  %.2fx\n", rc / oi);
    double bc = n / median(t_batch_c), bs = n / median(t_batch_s), ns = n / median(t_near_s);
    double line_ns = 1e9 * median(t_indep) / n, chase_ns = 1e9 * median(t_chase) / n;
    printf("  pseq_environment1d_batch, coherent P   %7.2f M lookups/s   %.2fx  %.2fx OpenImageIO (target >= 2x), "
           "%.2fx one-probe bilinear (target >= 1x)\n",
           bc / 1e6, bc / env, bc / oi, bc / env);
    printf("  pseq_environment1d_batch, random P     %7.2f M lookups/s   %.2fx  %.2fx nearest, random P "
           "(%.2f M/s; target >= 0.8x)\n",
           bs / 1e6, bs / env, bs / ns, ns / 1e6);
    printf("  memory: a random cache line %.1f ns when independent, %.1f ns when dependent; a lookup reads 8 texels "
           "in 2 slices (4 lines): bound %.2f M lookups/s, the batch reaches %.2f of it\n",
           line_ns, chase_ns, 1e3 / (4 * line_ns), bs / (1e9 / (4 * line_ns)));
    printf("  values against OpenImageIO: median relative difference %.1e, 99th percentile %.1e\n",
           diffs[diffs.size() / 2], diffs[diffs.size() * 99 / 100]);
    if (sink == 12345.678)
        printf(" ");
    TextureSystem::destroy(ts);
    pseq_env1d_destroy(&e);
    pseq_env1d_destroy(&en);
    pseq_env_volume_close(&v);
    remove(vol.c_str());
    remove(exr.c_str());
    rmdir(dir.c_str());
    return 0;
}
