#ifndef VOX_VERSION_H
#define VOX_VERSION_H
#define VOX_VERSION "0.1.0"
#endif
