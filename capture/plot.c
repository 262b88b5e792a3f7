/* plot.c — line plots with cairo, as PNG and SVG (see plot.h). */
#include "plot.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "pseq_temp.h"

#define MARGIN_L 86.0
#define MARGIN_R 24.0
#define MARGIN_T 64.0
#define MARGIN_B 58.0
#define FONT "sans-serif"

typedef struct frame {
    double x0, y0, x1, y1; /* plot area in points, y0 the top */
    const plot_t *p;
} frame_t;

static double axis_fraction(const plot_axis_t *a, double v)
{
    if (a->log)
        return (log10(v) - log10(a->min)) / (log10(a->max) - log10(a->min));
    return (v - a->min) / (a->max - a->min);
}

static double map_x(const frame_t *f, double v)
{
    return f->x0 + (f->x1 - f->x0) * axis_fraction(&f->p->x, v);
}

static double map_y(const frame_t *f, double v)
{
    return f->y1 - (f->y1 - f->y0) * axis_fraction(&f->p->y, v);
}

static void text_at(cairo_t *cr, const char *s, double x, double y, double ax, double ay)
{
    cairo_text_extents_t e;
    cairo_text_extents(cr, s, &e);
    cairo_move_to(cr, x - e.width * ax - e.x_bearing, y - e.height * ay - e.y_bearing);
    cairo_show_text(cr, s);
}

/* "10" with a superscript exponent, anchored like text_at. */
static void power_label(cairo_t *cr, int k, double x, double y, double ax, double ay)
{
    char ex[16];
    snprintf(ex, sizeof ex, "%d", k);
    cairo_text_extents_t eb, ee;
    cairo_text_extents(cr, "10", &eb);
    cairo_save(cr);
    cairo_set_font_size(cr, 8.5);
    cairo_text_extents(cr, ex, &ee);
    cairo_restore(cr);
    double w = eb.x_advance + ee.x_advance, h = eb.height + 0.45 * eb.height;
    double left = x - w * ax, top = y - h * ay;
    cairo_move_to(cr, left, top + h);
    cairo_show_text(cr, "10");
    cairo_save(cr);
    cairo_set_font_size(cr, 8.5);
    cairo_move_to(cr, left + eb.x_advance, top + ee.height);
    cairo_show_text(cr, ex);
    cairo_restore(cr);
}

static void value_label(char *buf, size_t size, const plot_axis_t *a, double v)
{
    if (a->percent) {
        double pc = v * 100;
        snprintf(buf, size, pc >= 1 ? "%.0f%%" : "%.2g%%", pc);
    } else {
        snprintf(buf, size, "%g", v);
    }
}

/* One tick at `pos` along an axis: a grid line across the plot of width
 * `grid` (0: none), a tick mark of `len` inwards, and an optional label. */
static void tick(cairo_t *cr, const frame_t *f, double pos, int horizontal, double grid, double len)
{
    if (grid > 0) {
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_set_line_width(cr, grid);
        if (horizontal) {
            cairo_move_to(cr, pos, f->y0);
            cairo_line_to(cr, pos, f->y1);
        } else {
            cairo_move_to(cr, f->x0, pos);
            cairo_line_to(cr, f->x1, pos);
        }
        cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 0.8);
    if (horizontal) {
        cairo_move_to(cr, pos, f->y1);
        cairo_line_to(cr, pos, f->y1 - len);
    } else {
        cairo_move_to(cr, f->x0, pos);
        cairo_line_to(cr, f->x0 + len, pos);
    }
    cairo_stroke(cr);
}

static void tick_text(cairo_t *cr, const frame_t *f, double pos, int horizontal, const char *text)
{
    if (horizontal)
        text_at(cr, text, pos, f->y1 + 6, 0.5, 0);
    else
        text_at(cr, text, f->x0 - 6, pos, 1, 0.5);
}

/* Ticks along one axis; `horizontal` for x. Draws grid, ticks and labels. */
static void draw_ticks(cairo_t *cr, const frame_t *f, const plot_axis_t *a, int horizontal)
{
    double lo = a->min, hi = a->max;
    char buf[32];
    cairo_set_font_size(cr, 11);
    if (a->log) {
        for (int k = (int)floor(log10(lo)); k <= (int)ceil(log10(hi)); k++)
            for (int m = 1; m <= 9; m++) {
                double v = m * pow(10.0, k);
                if (v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9))
                    continue;
                double pos = horizontal ? map_x(f, v) : map_y(f, v);
                int major = m == 1;
                tick(cr, f, pos, horizontal, major ? 0.8 : 0.4, major ? 6 : 3);
                if (!major)
                    continue;
                if (a->percent) {
                    value_label(buf, sizeof buf, a, v);
                    tick_text(cr, f, pos, horizontal, buf);
                } else if (horizontal) {
                    power_label(cr, k, pos, f->y1 + 6, 0.5, 0);
                } else {
                    power_label(cr, k, f->x0 - 6, pos, 1, 0.5);
                }
            }
        return;
    }
    /* Linear: steps of 1, 2 or 5 times a power of ten, about 6 of them. */
    double raw = (hi - lo) / 6, mag = pow(10.0, floor(log10(raw))), step = mag;
    if (raw / mag > 5)
        step = 10 * mag;
    else if (raw / mag > 2)
        step = 5 * mag;
    else if (raw / mag > 1)
        step = 2 * mag;
    for (double v = ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
        double pos = horizontal ? map_x(f, v) : map_y(f, v);
        tick(cr, f, pos, horizontal, 0.6, 6);
        value_label(buf, sizeof buf, a, fabs(v) < step * 1e-9 ? 0 : v);
        tick_text(cr, f, pos, horizontal, buf);
    }
}

static void draw_series(cairo_t *cr, const frame_t *f, const plot_series_t *s)
{
    cairo_save(cr);
    cairo_rectangle(cr, f->x0, f->y0, f->x1 - f->x0, f->y1 - f->y0);
    cairo_clip(cr);
    cairo_set_source_rgb(cr, s->rgb[0], s->rgb[1], s->rgb[2]);
    cairo_set_line_width(cr, s->line_width > 0 ? s->line_width : 1.5);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    if (s->dashed) {
        const double dash[2] = { 6, 4 };
        cairo_set_dash(cr, dash, 2, 0);
    }
    int open = 0;
    for (size_t i = 0; i < s->n; i++) {
        double x = s->x[i], y = s->y[i];
        int ok = isfinite(x) && isfinite(y) && (!f->p->x.log || x > 0) && (!f->p->y.log || y > 0);
        if (!ok) {
            open = 0;
            continue;
        }
        /* Keep far-off points finite for cairo; the clip trims them. */
        double px = fmax(-1e5, fmin(1e5, map_x(f, x))), py = fmax(-1e5, fmin(1e5, map_y(f, y)));
        if (open)
            cairo_line_to(cr, px, py);
        else
            cairo_move_to(cr, px, py);
        open = 1;
    }
    cairo_stroke(cr);
    cairo_restore(cr);
}

static void draw_legend(cairo_t *cr, const frame_t *f)
{
    const plot_t *p = f->p;
    cairo_set_font_size(cr, 11);
    double w = 0;
    for (size_t i = 0; i < p->series_count; i++) {
        cairo_text_extents_t e;
        cairo_text_extents(cr, p->series[i].label ? p->series[i].label : "", &e);
        w = fmax(w, e.x_advance);
    }
    double row = 17, bw = w + 52, bh = row * p->series_count + 10;
    double bx = f->x1 - bw - 10, by = f->y0 + 10;
    cairo_rectangle(cr, bx, by, bw, bh);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.92);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 0.6);
    cairo_stroke(cr);
    for (size_t i = 0; i < p->series_count; i++) {
        const plot_series_t *s = &p->series[i];
        double y = by + 5 + row * (i + 0.5);
        cairo_save(cr);
        cairo_set_source_rgb(cr, s->rgb[0], s->rgb[1], s->rgb[2]);
        cairo_set_line_width(cr, s->line_width > 0 ? s->line_width : 1.5);
        if (s->dashed) {
            const double dash[2] = { 6, 4 };
            cairo_set_dash(cr, dash, 2, 0);
        }
        cairo_move_to(cr, bx + 8, y);
        cairo_line_to(cr, bx + 38, y);
        cairo_stroke(cr);
        cairo_restore(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        text_at(cr, s->label ? s->label : "", bx + 44, y, 0, 0.5);
    }
}

static void draw(cairo_t *cr, const plot_t *p, double width, double height)
{
    frame_t f = { MARGIN_L, MARGIN_T, width - MARGIN_R, height - MARGIN_B, p };
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    draw_ticks(cr, &f, &p->x, 1);
    draw_ticks(cr, &f, &p->y, 0);
    for (size_t i = 0; i < p->series_count; i++)
        draw_series(cr, &f, &p->series[i]);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, f.x0, f.y0, f.x1 - f.x0, f.y1 - f.y0);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 12.5);
    if (p->x.label)
        text_at(cr, p->x.label, 0.5 * (f.x0 + f.x1), height - 8, 0.5, 1);
    if (p->y.label) {
        cairo_save(cr);
        cairo_translate(cr, 16, 0.5 * (f.y0 + f.y1));
        cairo_rotate(cr, -M_PI / 2);
        text_at(cr, p->y.label, 0, 0, 0.5, 0.5);
        cairo_restore(cr);
    }
    if (p->title) {
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, 15);
        text_at(cr, p->title, 0.5 * (f.x0 + f.x1), 10, 0.5, 0);
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    }
    if (p->note) {
        cairo_set_font_size(cr, 11);
        text_at(cr, p->note, 0.5 * (f.x0 + f.x1), 34, 0.5, 0);
    }
    if (p->series_count)
        draw_legend(cr, &f);
}

static pseq_result_t finish(const char *tmp, const char *path, cairo_status_t st, char message[512])
{
    if (st != CAIRO_STATUS_SUCCESS) {
        unlink(tmp);
        snprintf(message, 512, "%s: %s", path, cairo_status_to_string(st));
        return PSEQ_ERR_IO;
    }
    if (rename(tmp, path) != 0) {
        snprintf(message, 512, "%s: %s", path, strerror(errno));
        unlink(tmp);
        return PSEQ_ERR_IO;
    }
    return PSEQ_OK;
}

pseq_result_t plot_write(const plot_t *p, const char *png_path, const char *svg_path, char message[512])
{
    double w = p->width_pt > 0 ? p->width_pt : 720, h = p->height_pt > 0 ? p->height_pt : 450;
    char tmp[4200];
    message[0] = 0;
    if (png_path) {
        const double scale = 2; /* 1440 × 900 pixels for the default size */
        cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)(w * scale), (int)(h * scale));
        cairo_t *cr = cairo_create(s);
        cairo_scale(cr, scale, scale);
        draw(cr, p, w, h);
        cairo_status_t st = cairo_status(cr);
        cairo_destroy(cr);
        snprintf(tmp, sizeof tmp, "%s.tmp-%ld", png_path, (long)getpid());
        int ticket = pseq_temp_register(tmp); /* a signal removes it (pseq_temp.h) */
        if (st == CAIRO_STATUS_SUCCESS)
            st = cairo_surface_write_to_png(s, tmp);
        cairo_surface_destroy(s);
        pseq_result_t rc = finish(tmp, png_path, st, message);
        pseq_temp_forget(ticket);
        if (rc)
            return rc;
    }
    if (svg_path) {
        snprintf(tmp, sizeof tmp, "%s.tmp-%ld", svg_path, (long)getpid());
        int ticket = pseq_temp_register(tmp);
        cairo_surface_t *s = cairo_svg_surface_create(tmp, w, h);
        cairo_t *cr = cairo_create(s);
        draw(cr, p, w, h);
        cairo_status_t st = cairo_status(cr);
        cairo_destroy(cr);
        cairo_surface_finish(s);
        if (st == CAIRO_STATUS_SUCCESS)
            st = cairo_surface_status(s);
        cairo_surface_destroy(s);
        pseq_result_t rc = finish(tmp, svg_path, st, message);
        pseq_temp_forget(ticket);
        if (rc)
            return rc;
    }
    return PSEQ_OK;
}
