from .cli import main
from .fmu.process_exit import exit_process

# not SystemExit alone: after ``moorline fmu run`` pythonfmu's exit-time bug may abort the
# finished process and lose its exit code (moorline.fmu.process_exit)
exit_process(main())
