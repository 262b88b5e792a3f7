/* farm_command.c — run one Slurm client and read what it prints
 * (farm_internal.h). posix_spawnp, not a shell: arguments are never
 * re-parsed. */
#include <errno.h>
#include <fcntl.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "libformat/farm/farm_internal.h"

extern char **environ;

const char *farm_first_line(const char *text, char *line, size_t size)
{
    size_t n = strcspn(text, "\n");
    snprintf(line, size, "%.*s", (int)n, text);
    return line;
}

int farm_command(const char *const *argv, char *out, size_t size)
{
    int fd[2];
    if (pipe2(fd, O_CLOEXEC) != 0)
        return -1;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, fd[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fd[1], STDERR_FILENO);
    pid_t pid;
    int e = posix_spawnp(&pid, argv[0], &actions, NULL, (char *const *)argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fd[1]);
    if (e) {
        close(fd[0]);
        errno = e;
        return -1;
    }
    size_t used = 0;
    char sink[4096];
    for (;;) {
        /* read to the end whatever the buffer holds, so the client never blocks on a full pipe */
        char *at = used + 1 < size ? out + used : sink;
        size_t room = used + 1 < size ? size - 1 - used : sizeof sink;
        ssize_t got = read(fd[0], at, room);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            break;
        if (at != sink)
            used += (size_t)got;
    }
    close(fd[0]);
    if (size)
        out[used] = 0;
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
