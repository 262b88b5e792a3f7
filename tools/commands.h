/* commands.h — the table of pseq subcommands, one line each:
 * PSEQ_COMMAND(name, function, one-line summary). The function lives in
 * tools/cmd_<name>.c and takes (argc, argv) with argv[0] the command name. */

/* the container (libformat/) */
PSEQ_COMMAND("info", cmd_info, "show what a container holds")
PSEQ_COMMAND("verify", cmd_verify, "check every checksum and structural rule")
PSEQ_COMMAND("recover", cmd_recover, "rebuild a damaged or unfinished container")
PSEQ_COMMAND("archive", cmd_archive, "catalogue, search, scrub and export many containers (SQLite)")

/* capture: sensor model, simulator, recorder, importers (capture/) */
PSEQ_COMMAND("capture", cmd_capture, "simulate a capture rig, or record a camera host's stream")
PSEQ_COMMAND("plan", cmd_plan, "frame rate, bandwidth, dynamic range and Fig. 5 of a sensor configuration")
PSEQ_COMMAND("import", cmd_import, "store existing HDR probe images and tracking as a container")

/* assembly and calibration (capture/) */
PSEQ_COMMAND("assemble", cmd_assemble, "assemble raw frames into HDR probes and a probe volume")
PSEQ_COMMAND("calibrate", cmd_calibrate, "estimate the sphere, channel rotations, dark and flat from captures")
PSEQ_COMMAND("track", cmd_track, "estimate each frame's pose from the probe images (landmarks, bundle adjustment)")

/* rendering (render/) */
PSEQ_COMMAND("render", cmd_render, "render a scene lit by a probe volume (environment1D)")
PSEQ_COMMAND("fig9", cmd_fig9, "the paper's Fig. 9 with numbers: truth vs nearest vs reprojected")
PSEQ_COMMAND("fig7", cmd_fig7, "Fig. 7 vs Fig. 1: one probe per frame vs spatially varying, flicker")

/* export and conversion */
PSEQ_COMMAND("export", cmd_export, "write probes as OpenEXR, volumes as OpenVDB")
PSEQ_COMMAND("convert", cmd_convert, "resample, crop and re-compress a container")

/* running renders, assemblies and conversions on a Slurm cluster (libformat/farm/) */
PSEQ_COMMAND("farm", cmd_farm, "run a render, assemblies or conversions as Slurm job arrays")

/* the end-to-end demo */
