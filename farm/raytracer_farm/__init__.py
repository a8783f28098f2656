"""Render raytracer jobs on several machines with Dask distributed.

A job is a scene (an exported scene file, or a .blend the driver exports with Blender), a list
of frames, and a split of each frame into regions and sample ranges. ``raytracer plan`` says
which parts a job has; each part is one ``raytracer render`` on some worker; ``raytracer merge``
puts each frame back together. Dask only moves bytes and runs tasks: the scene and the files it
reads travel with the tasks (no shared file system), and workers need nothing but Dask and the
``raytracer`` binary.

    python -m raytracer_farm scene.blend --frames 1-250 -o out/frame_####.png \\
        --scheduler tcp://host:8786

Modules: ``job`` plans a job and keeps its parts on disk (a job run again skips the parts it
has); ``worker`` is the one function workers run; ``run`` drives a Dask client; ``__main__``
is the command line.
"""

from .job import FarmError, Job, plan_job
from .run import run_job

__all__ = ["FarmError", "Job", "plan_job", "run_job"]
