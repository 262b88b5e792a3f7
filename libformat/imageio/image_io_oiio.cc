// image_io_oiio.cc — the module pseq-oiio.so: OpenImageIO behind the table
// of entry points (oiio_module.h) that image_io.c loads with dlopen
// (module_load.h). Every entry point catches all exceptions and returns a
// result code.
#include "oiio_module.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>
#include <vector>

using namespace OIIO;

static pseq_result_t say(char *message, pseq_result_t code, const std::string &text)
{
    if (message)
        std::snprintf(message, 512, "%s", text.c_str());
    return code;
}

/* The sRGB transfer function and its inverse (IEC 61966-2-1). */
static float srgb_decode(float v)
{
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

static float srgb_encode(float v)
{
    if (!(v > 0))
        return 0;
    if (v >= 1)
        return 1;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

static pseq_result_t oiio_read(const char *path, uint32_t want_channels, uint32_t max_side, pseq_raster_t *image,
                               pseq_raster_source_t *source, pseq_raster_attribute_t *attributes, size_t count,
                               char message[512])
{
    try {
        std::memset(image, 0, sizeof *image);
        std::memset(source, 0, sizeof *source);
        auto in = ImageInput::open(path);
        if (!in)
            return say(message, PSEQ_ERR_IO, std::string(path) + ": " + OIIO::geterror());
        const ImageSpec &spec = in->spec();
        if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || (uint32_t)spec.width > max_side ||
            (uint32_t)spec.height > max_side)
            return say(message, PSEQ_ERR_LIMIT,
                       std::string(path) + ": image of " + std::to_string(spec.width) + "x" +
                           std::to_string(spec.height) + " exceeds the limit of " + std::to_string(max_side));
        for (size_t i = 0; i < count; i++) {
            const ParamValue *p = spec.find_attribute(attributes[i].name, TypeDesc::STRING);
            std::snprintf(attributes[i].value, sizeof attributes[i].value, "%s",
                          p ? p->get_string().c_str() : "");
        }
        uint32_t w = (uint32_t)spec.width, h = (uint32_t)spec.height, nc = (uint32_t)spec.nchannels;
        std::vector<float> all((size_t)w * h * nc);
        if (!in->read_image(0, 0, 0, nc, TypeDesc::FLOAT, all.data()))
            return say(message, PSEQ_ERR_IO, std::string(path) + ": " + in->geterror());
        in->close();
        int integer = spec.format.basetype != TypeDesc::FLOAT && spec.format.basetype != TypeDesc::HALF &&
                      spec.format.basetype != TypeDesc::DOUBLE;
        std::string space = spec.get_string_attribute("oiio:ColorSpace");
        int srgb = integer && (space == "sRGB" || space == "srgb_rec709_scene" || space.empty());
        if (srgb)
            for (size_t i = 0; i < all.size(); i++)
                if ((int)(i % nc) != spec.alpha_channel)
                    all[i] = srgb_decode(all[i]);
        uint32_t out_c = want_channels ? want_channels : nc;
        float *px = (float *)std::malloc((size_t)w * h * out_c * sizeof(float));
        if (!px)
            return say(message, PSEQ_ERR_OUT_OF_MEMORY, std::string(path) + ": out of memory");
        for (size_t i = 0; i < (size_t)w * h; i++)
            for (uint32_t c = 0; c < out_c; c++) {
                // grey replicates into RGB; missing channels become 0; extra (alpha) are dropped
                uint32_t src = nc == 1 && out_c >= 3 && c < 3 ? 0 : c;
                px[i * out_c + c] = src < nc ? all[i * nc + src] : 0.0f;
            }
        image->width = w;
        image->height = h;
        image->channels = out_c;
        image->pixels = px;
        source->integer_bits = integer ? (uint32_t)spec.format.size() * 8 : 0;
        source->srgb_decoded = srgb;
        return PSEQ_OK;
    } catch (const std::exception &e) {
        return say(message, PSEQ_ERR_IO, std::string(path) + ": " + e.what());
    } catch (...) {
        return say(message, PSEQ_ERR_IO, std::string(path) + ": unknown error reading the image");
    }
}

// oiio_module.h's encode. The caller owns the temporary file, its checked
// writes and its renaming (image_io.c, pseq_output.h): OpenImageIO's own file
// writing let a full disk pass as success.
static pseq_result_t oiio_encode(const char *path, const char *file_path, const pseq_raster_t *image, int encoding,
                                 const pseq_raster_attribute_t *attributes, size_t count, unsigned char **bytes,
                                 size_t *size, char message[512])
{
    *bytes = nullptr;
    *size = 0;
    try {
        std::string p(path);
        if (!image || !image->pixels || !image->width || !image->height || !image->channels)
            return say(message, PSEQ_ERR_INVALID_ARGUMENT, p + ": empty image");
        auto out = ImageOutput::create(p);
        if (!out)
            return say(message, PSEQ_ERR_UNSUPPORTED, p + ": " + OIIO::geterror());
        TypeDesc type = encoding == PSEQ_RASTER_UINT8 ? TypeDesc::UINT8
                        : encoding == PSEQ_RASTER_HALF ? TypeDesc::HALF
                                                      : TypeDesc::FLOAT;
        ImageSpec spec((int)image->width, (int)image->height, (int)image->channels, type);
        if (encoding == PSEQ_RASTER_UINT8)
            spec.attribute("oiio:ColorSpace", "sRGB");
        for (size_t i = 0; i < count; i++)
            spec.attribute(attributes[i].name, attributes[i].value);
        std::vector<unsigned char> buffer;
        Filesystem::IOVecOutput memory(buffer);
        bool in_memory = out->supports("ioproxy") && out->set_ioproxy(&memory);
        if (!out->open(in_memory ? p : std::string(file_path), spec))
            return say(message, PSEQ_ERR_IO, p + ": " + out->geterror());
        bool ok;
        if (encoding == PSEQ_RASTER_UINT8) {
            size_t n = (size_t)image->width * image->height * image->channels;
            std::vector<float> enc(n);
            for (size_t i = 0; i < n; i++)
                enc[i] = srgb_encode(image->pixels[i]);
            ok = out->write_image(TypeDesc::FLOAT, enc.data());
        } else {
            ok = out->write_image(TypeDesc::FLOAT, image->pixels);
        }
        if (!ok || !out->close())
            return say(message, PSEQ_ERR_IO, p + ": " + out->geterror());
        if (in_memory) {
            *bytes = (unsigned char *)std::malloc(buffer.size() ? buffer.size() : 1);
            if (!*bytes)
                return say(message, PSEQ_ERR_OUT_OF_MEMORY, p + ": out of memory");
            std::memcpy(*bytes, buffer.data(), buffer.size());
            *size = buffer.size();
        }
        return PSEQ_OK;
    } catch (const std::exception &e) {
        return say(message, PSEQ_ERR_IO, std::string(path) + ": " + e.what());
    } catch (...) {
        return say(message, PSEQ_ERR_IO, std::string(path) + ": unknown error writing the image");
    }
}

// The module's one entry point (oiio_module.h): image_io.c finds it with
// dlsym and checks its size and version before any call.
extern "C" __attribute__((visibility("default"))) const pseq_oiio_ops_t pseq_oiio_module_ops = {
    sizeof(pseq_oiio_ops_t), PSEQ_OIIO_MODULE_VERSION, oiio_read, oiio_encode,
};
