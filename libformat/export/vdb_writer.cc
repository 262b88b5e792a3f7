// vdb_writer.cc — the only file that includes OpenVDB (it compiles for a
// while): float and Vec3f grids with affine transforms and metadata, behind
// the C header pseq_vdb.h. Built as the module pseq-vdb.so, loaded on first
// use by vdb_module.c (OpenVDB's libraries take ~60 ms to load and
// initialise, which every pseq command would otherwise pay). Every entry
// point catches every exception.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "pseq_vdb.h"
#include "vdb_module.h"

struct pseq_vdb_module_writer {
    std::string path, file_path; // the destination (for messages), the file written
    uint32_t flags = 0;
    openvdb::GridPtrVec grids;
    std::vector<uint32_t> components;
    openvdb::MetaMap file_meta;
    char message[512] = "";
    bool finished = false;
};

namespace {

pseq_result_t fail(pseq_vdb_module_writer_t *w, pseq_result_t code, const std::string &what)
{
    std::snprintf(w->message, sizeof w->message, "%s: %s", w->path.c_str(), what.c_str());
    return code;
}

// Run `body`, turning exceptions into result codes with a message.
template <typename F> pseq_result_t guarded(pseq_vdb_module_writer_t *w, F body)
{
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    try {
        return body();
    } catch (const std::bad_alloc &) {
        return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory");
    } catch (const openvdb::IoError &e) {
        return fail(w, PSEQ_ERR_IO, std::string("OpenVDB: ") + e.what());
    } catch (const std::exception &e) {
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, std::string("OpenVDB: ") + e.what());
    } catch (...) {
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "OpenVDB: unknown exception");
    }
}

// openvdb::io::File::write closes its std::ofstream without looking at it,
// so a full disk passed silently and left a truncated file. The archive's
// stream writer is protected; a subclass hands it a stream whose state is
// checked after the writes and after the close.
class CheckedFile : public openvdb::io::File {
public:
    using File::File;
    void write_to(std::ostream &os, const openvdb::GridPtrVec &grids, const openvdb::MetaMap &meta) const
    {
        Archive::write(os, grids, /*seekable=*/true, meta);
    }
};

// Write the grids to `path`; "" when every byte reached the file, else
// the reason (strerror).
std::string write_checked(const std::string &path, const openvdb::GridPtrVec &grids, const openvdb::MetaMap &meta)
{
    std::ofstream os;
    errno = 0;
    os.open(path, std::ios_base::out | std::ios_base::binary | std::ios_base::trunc);
    if (!os)
        return std::strerror(errno ? errno : EIO);
    CheckedFile(path).write_to(os, grids, meta);
    bool written = os.good();
    int e = errno; // from the write that failed, if one did
    if (written) {
        os.close(); // flushes the last buffer and closes: both can fail
        written = !os.fail();
        e = errno;
    }
    if (!written)
        return std::strerror(e ? e : EIO);
    return "";
}

openvdb::MetaMap *meta_of(pseq_vdb_module_writer_t *w, int grid)
{
    if (grid == -1)
        return &w->file_meta;
    if (grid < 0 || (size_t)grid >= w->grids.size())
        return nullptr;
    return w->grids[(size_t)grid].get();
}

template <typename GridT, typename Value>
void set_block(GridT &g, const int32_t o[3], const uint32_t d[3], const float *v, const uint8_t *active, Value make)
{
    auto acc = g.getAccessor();
    size_t n = 0;
    for (uint32_t z = 0; z < d[2]; z++)
        for (uint32_t y = 0; y < d[1]; y++)
            for (uint32_t x = 0; x < d[0]; x++, n++)
                if (!active || active[n])
                    acc.setValueOn(openvdb::Coord(o[0] + (int32_t)x, o[1] + (int32_t)y, o[2] + (int32_t)z),
                                   make(v, n));
}

template <typename GridT, typename Value>
void set_voxels(GridT &g, const int32_t *ijk, const float *v, size_t count, Value make)
{
    auto acc = g.getAccessor();
    for (size_t n = 0; n < count; n++)
        acc.setValueOn(openvdb::Coord(ijk[3 * n], ijk[3 * n + 1], ijk[3 * n + 2]), make(v, n));
}

openvdb::Vec3s vec3(const float *v, size_t n)
{
    return openvdb::Vec3s(v[3 * n], v[3 * n + 1], v[3 * n + 2]);
}

float scalar(const float *v, size_t n)
{
    return v[n];
}



pseq_result_t vdb_open(pseq_vdb_module_writer_t **out, const char *path, const char *file_path, uint32_t flags)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = nullptr;
    pseq_vdb_module_writer_t *w = new (std::nothrow) pseq_vdb_module_writer_t;
    if (!w)
        return PSEQ_ERR_OUT_OF_MEMORY;
    *out = w;
    return guarded(w, [&]() -> pseq_result_t {
        if (!path || !*path || !file_path || !*file_path)
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "no output path");
        w->path = path;
        w->file_path = file_path;
        w->flags = flags;
        openvdb::initialize();
        return PSEQ_OK;
    });
}

pseq_result_t vdb_add_grid(pseq_vdb_module_writer_t *w, const pseq_vdb_grid_desc_t *d, int *grid)
{
    return guarded(w, [&]() -> pseq_result_t {
        if (!d || !d->name || !grid || (d->components != 1 && d->components != 3) ||
            d->grid_class > PSEQ_VDB_STAGGERED || d->vector_type > PSEQ_VDB_VEC_CONTRAVARIANT_ABSOLUTE)
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "bad grid description");
        openvdb::GridBase::Ptr g;
        if (d->components == 1)
            g = openvdb::FloatGrid::create(0.0f);
        else
            g = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        g->setName(d->name);
        g->setGridClass(static_cast<openvdb::GridClass>(d->grid_class));
        if (d->components == 3)
            g->setVectorType(static_cast<openvdb::VecType>(d->vector_type));
        g->setSaveFloatAsHalf((w->flags & PSEQ_VDB_HALF) != 0);
        // OpenVDB multiplies row vectors from the left: its matrix is ours transposed.
        openvdb::Mat4d m;
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                m(c, r) = d->index_to_world[4 * r + c];
        g->setTransform(openvdb::math::Transform::createLinearTransform(m));
        w->grids.push_back(g);
        w->components.push_back(d->components);
        *grid = (int)w->grids.size() - 1;
        return PSEQ_OK;
    });
}

pseq_result_t vdb_set_block(pseq_vdb_module_writer_t *w, int grid, const int32_t origin[3], const uint32_t dims[3],
                                 const float *values, const uint8_t *active)
{
    return guarded(w, [&]() -> pseq_result_t {
        if (grid < 0 || (size_t)grid >= w->grids.size() || !origin || !dims || !values)
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "bad voxel block");
        openvdb::GridBase &base = *w->grids[(size_t)grid];
        if (w->components[(size_t)grid] == 1)
            set_block(static_cast<openvdb::FloatGrid &>(base), origin, dims, values, active, scalar);
        else
            set_block(static_cast<openvdb::Vec3SGrid &>(base), origin, dims, values, active, vec3);
        return PSEQ_OK;
    });
}

pseq_result_t vdb_set_voxels(pseq_vdb_module_writer_t *w, int grid, const int32_t *ijk, const float *values,
                                  size_t count)
{
    return guarded(w, [&]() -> pseq_result_t {
        if (grid < 0 || (size_t)grid >= w->grids.size() || (count && (!ijk || !values)))
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "bad voxel list");
        openvdb::GridBase &base = *w->grids[(size_t)grid];
        if (w->components[(size_t)grid] == 1)
            set_voxels(static_cast<openvdb::FloatGrid &>(base), ijk, values, count, scalar);
        else
            set_voxels(static_cast<openvdb::Vec3SGrid &>(base), ijk, values, count, vec3);
        return PSEQ_OK;
    });
}

pseq_result_t vdb_meta_string(pseq_vdb_module_writer_t *w, int grid, const char *key, const char *value)
{
    return guarded(w, [&]() -> pseq_result_t {
        openvdb::MetaMap *m = meta_of(w, grid);
        if (!m || !key || !value)
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "bad metadata");
        m->insertMeta(key, openvdb::StringMetadata(value));
        return PSEQ_OK;
    });
}

pseq_result_t vdb_meta_double(pseq_vdb_module_writer_t *w, int grid, const char *key, double value)
{
    return guarded(w, [&]() -> pseq_result_t {
        openvdb::MetaMap *m = meta_of(w, grid);
        if (!m || !key)
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "bad metadata");
        m->insertMeta(key, openvdb::DoubleMetadata(value));
        return PSEQ_OK;
    });
}

pseq_result_t vdb_meta_int(pseq_vdb_module_writer_t *w, int grid, const char *key, int64_t value)
{
    return guarded(w, [&]() -> pseq_result_t {
        openvdb::MetaMap *m = meta_of(w, grid);
        if (!m || !key)
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "bad metadata");
        m->insertMeta(key, openvdb::Int64Metadata(value));
        return PSEQ_OK;
    });
}

pseq_result_t vdb_meta_vec3d(pseq_vdb_module_writer_t *w, int grid, const char *key, const double value[3])
{
    return guarded(w, [&]() -> pseq_result_t {
        openvdb::MetaMap *m = meta_of(w, grid);
        if (!m || !key || !value)
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "bad metadata");
        m->insertMeta(key, openvdb::Vec3DMetadata(openvdb::Vec3d(value[0], value[1], value[2])));
        return PSEQ_OK;
    });
}

uint64_t vdb_active_voxels(const pseq_vdb_module_writer_t *w, int grid)
{
    try {
        if (!w || grid < 0 || (size_t)grid >= w->grids.size())
            return 0;
        return w->grids[(size_t)grid]->activeVoxelCount();
    } catch (...) {
        return 0;
    }
}

pseq_result_t vdb_finish(pseq_vdb_module_writer_t *w)
{
    return guarded(w, [&]() -> pseq_result_t {
        if (w->finished)
            return fail(w, PSEQ_ERR_STATE, "already finished");
        w->finished = true;
        if (w->grids.empty())
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "no grids to write");
        std::string why = write_checked(w->file_path, w->grids, w->file_meta);
        return why.empty() ? PSEQ_OK : fail(w, PSEQ_ERR_IO, why);
    });
}

void vdb_close(pseq_vdb_module_writer_t **w)
{
    if (!w || !*w)
        return;
    try {
        delete *w;
    } catch (...) {
    }
    *w = nullptr;
}

const char *vdb_message(const pseq_vdb_module_writer_t *w)
{
    return w ? w->message : "";
}

} // namespace

// The module's one entry point (vdb_module.h): libpseq-export finds it with
// dlsym, so that OpenVDB loads only when a VDB is written.
extern "C" __attribute__((visibility("default"))) const pseq_vdb_ops_t pseq_vdb_module_ops = {
    sizeof(pseq_vdb_ops_t), PSEQ_VDB_MODULE_VERSION, vdb_open,       vdb_add_grid,      vdb_set_block,
    vdb_set_voxels,         vdb_meta_string,         vdb_meta_double, vdb_meta_int,      vdb_meta_vec3d,
    vdb_active_voxels,      vdb_finish,              vdb_close,       vdb_message,
};
