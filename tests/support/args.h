/*
 * args.h - test helpers: a command line as a program's main gets it.
 */
#ifndef VOX_TEST_ARGS_H
#define VOX_TEST_ARGS_H

/*
 * Split "@prog @line" at blanks into @argv (at most @max - 1 words, then
 * NULL).  The words point into one buffer of this helper's, which the next
 * call reuses (a parsed command line keeps pointers into it: use it before
 * the next split).  Returns argc.
 */
int args_split(const char *prog, const char *line, char **argv, int max);

#endif
