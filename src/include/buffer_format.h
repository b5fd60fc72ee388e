/*
 * Buffers of numpy arrays in the core's extensions: the item format (PEP 3118 struct syntax)
 * and a typed, C-contiguous view of one.
 */

#ifndef SBOT_CORE_BUFFER_FORMAT_H
#define SBOT_CORE_BUFFER_FORMAT_H

#include <Python.h>
#include <string.h>

/* A buffer's struct item format without its byte-order prefix ("d", "f", "B", ...). */
static inline const char *
buffer_item_format(const Py_buffer *view)
{
    const char *f = view->format ? view->format : "B";
    return (f[0] == '<' || f[0] == '=' || f[0] == '@') ? f + 1 : f;
}

/* A C-contiguous buffer of items of struct format `format` ("d", "q", "B", ...). */
static inline int
get_buffer(PyObject *obj, Py_buffer *view, const char *format, Py_ssize_t itemsize,
           int writable, const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) {
        return -1;
    }
    const char *f = buffer_item_format(view);
    int ok = view->itemsize == itemsize && (strcmp(f, format) == 0 ||
             (itemsize == 8 && format[0] == 'q' && strcmp(f, "l") == 0));
    if (!ok) {
        PyErr_Format(PyExc_TypeError, "%s: expected items of type '%s', got '%s'", name,
                     format, f);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* In a kernel with Py_buffer *held[], int n_held and a `done:` label that releases them: get
 * one buffer (get_buffer's arguments) and remember it for release, or go to done. */
#define GET(obj, view, fmt, size, wr, name) \
    do { \
        if (get_buffer(obj, view, fmt, size, wr, name) < 0) goto done; \
        held[n_held++] = view; \
    } while (0)

#endif
