/* image_sheet.c — see image_sheet.h. */
#include <cairo.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "image_sheet.h"
#include "capture/plot.h"

static uint8_t srgb8(float v)
{
    double x = v > 0 ? v : 0;
    x = x >= 1 ? 1 : x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1 / 2.4) - 0.055;
    return (uint8_t)lrint(x * 255);
}

pseq_result_t sheet_write(const char *png_path, const char *title, const sheet_cell_t *cells, int cols, int rows,
                          uint32_t w, uint32_t h, char message[512])
{
    const int pad = 8, label_h = 22, title_h = 30;
    int W = cols * ((int)w + pad) + pad, H = title_h + rows * ((int)h + label_h + pad) + pad;
    cairo_surface_t *surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    cairo_surface_t *cell = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)w, (int)h);
    if (cairo_surface_status(surf) || cairo_surface_status(cell)) {
        cairo_surface_destroy(surf);
        cairo_surface_destroy(cell);
        snprintf(message, 512, "%s: cannot make a %dx%d image", png_path, W, H);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    cairo_t *cr = cairo_create(surf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 15);
    {
        cairo_text_extents_t ext;
        cairo_text_extents(cr, title, &ext);
        if (ext.x_advance > W - 2 * pad && ext.x_advance > 0)
            cairo_set_font_size(cr, fmax(7, 15.0 * (W - 2 * pad) / ext.x_advance));
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, pad, 20);
    cairo_show_text(cr, title);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 12);
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++) {
            const sheet_cell_t *sc = &cells[r * cols + c];
            double x0 = pad + c * ((int)w + pad), y0 = title_h + r * ((int)h + label_h + pad);
            if (sc->rgb) {
                cairo_surface_flush(cell);
                unsigned char *data = cairo_image_surface_get_data(cell);
                int stride = cairo_image_surface_get_stride(cell);
                for (uint32_t y = 0; y < h; y++)
                    for (uint32_t x = 0; x < w; x++) {
                        const float *p = sc->rgb + 3 * ((size_t)y * w + x);
                        uint32_t v = (uint32_t)srgb8(p[0]) << 16 | (uint32_t)srgb8(p[1]) << 8 | srgb8(p[2]);
                        memcpy(data + (size_t)y * stride + 4 * x, &v, 4);
                    }
                cairo_surface_mark_dirty(cell);
                cairo_set_source_surface(cr, cell, x0, y0);
                cairo_paint(cr);
            }
            if (sc->label) {
                /* shrink the label to its cell's width */
                cairo_text_extents_t ext;
                double size = 12;
                cairo_set_font_size(cr, size);
                cairo_text_extents(cr, sc->label, &ext);
                if (ext.x_advance > w && ext.x_advance > 0)
                    size = fmax(6, size * w / ext.x_advance);
                cairo_set_font_size(cr, size);
                cairo_set_source_rgb(cr, 0, 0, 0);
                cairo_move_to(cr, x0, y0 + h + 15);
                cairo_show_text(cr, sc->label);
            }
        }
    cairo_destroy(cr);
    pseq_result_t rc = plot_png_write(surf, png_path, message);
    cairo_surface_destroy(surf);
    cairo_surface_destroy(cell);
    return rc;
}
