/*
 * The item format of a buffer (PEP 3118 struct syntax), shared by the core's extensions.
 */

#ifndef SBOT_CORE_BUFFER_FORMAT_H
#define SBOT_CORE_BUFFER_FORMAT_H

#include <Python.h>

/* A buffer's struct item format without its byte-order prefix ("d", "f", "B", ...). */
static inline const char *
buffer_item_format(const Py_buffer *view)
{
    const char *f = view->format ? view->format : "B";
    return (f[0] == '<' || f[0] == '=' || f[0] == '@') ? f + 1 : f;
}

#endif
