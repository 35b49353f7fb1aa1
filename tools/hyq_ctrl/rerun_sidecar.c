/* rerun_sidecar.c - see the header. */
#define _GNU_SOURCE
#include "rerun_sidecar.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

struct rerun_sidecar {
    pid_t pid;
    trial_log_t *log;
};

static int wait_status(pid_t pid)
{
    int st = 0;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

rerun_sidecar_t *rerun_sidecar_start(char *const argv[], char *err, size_t errlen)
{
    int data[2], ready[2];
    if (pipe2(data, O_CLOEXEC) != 0 || pipe(ready) != 0) {
        snprintf(err, errlen, "pipe: %s", strerror(errno));
        return NULL;
    }
    /* A sidecar that dies must not kill the trial: writes then fail with EPIPE instead. */
    signal(SIGPIPE, SIG_IGN);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(err, errlen, "fork: %s", strerror(errno));
        return NULL;
    }
    if (pid == 0) {
        dup2(data[0], STDIN_FILENO);
        close(ready[0]);
        char fd_arg[32];
        snprintf(fd_arg, sizeof(fd_arg), "--ready-fd=%d", ready[1]);
        char *args[32];
        int n = 0;
        for (; argv[n] && n < 30; n++)
            args[n] = argv[n];
        args[n++] = fd_arg;
        args[n] = NULL;
        execv(args[0], args);
        fprintf(stderr, "hyq_ctrl: --rerun: cannot run %s: %s\n", args[0], strerror(errno));
        _exit(127);
    }
    close(data[0]);
    close(ready[1]);
    char line[16] = { 0 };
    ssize_t got = 0, r;
    while (got < (ssize_t)sizeof(line) - 1 && (r = read(ready[0], line + got, 1)) != 0) {
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0 || line[got] == '\n')
            break;
        got++;
    }
    close(ready[0]);
    if (strncmp(line, "ready", 5) != 0) {
        close(data[1]);
        int st = wait_status(pid);
        if (st == 2) /* bad input: the sidecar said why, in one line */
            err[0] = '\0';
        else
            snprintf(err, errlen, "the viewer sidecar %s failed (exit status %d)", argv[0], st);
        return NULL;
    }
    char path[64];
    snprintf(path, sizeof(path), "/dev/fd/%d", data[1]);
    rerun_sidecar_t *s = calloc(1, sizeof(*s));
    if (s)
        s->log = trial_log_open(path, err, errlen);
    close(data[1]);
    if (!s || !s->log) {
        if (!s)
            snprintf(err, errlen, "out of memory");
        free(s);
        wait_status(pid);
        return NULL;
    }
    s->pid = pid;
    return s;
}

trial_log_t *rerun_sidecar_log(rerun_sidecar_t *s) { return s->log; }

int rerun_sidecar_finish(rerun_sidecar_t *s)
{
    if (!s)
        return 0;
    trial_log_close(s->log);
    int st = wait_status(s->pid);
    free(s);
    return st;
}
