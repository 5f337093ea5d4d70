#ifndef SYMBOL_H
#define SYMBOL_H

/* Looking up an FMI function in a dlopen'ed FMU binary (test harness and benchmark driver). */

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void Function(void);

/* dlsym returns an object pointer; copying it into a function pointer keeps ISO C happy.
   A missing symbol ends the program (status 2). */
static inline Function *librarySymbol(void *library, const char *name) {
    void *address = dlsym(library, name);
    Function *f;
    if (!address) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    memcpy(&f, &address, sizeof(f));
    return f;
}

#endif /* SYMBOL_H */
