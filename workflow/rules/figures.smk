# The study's aggregate figures (PNG for the report, PDF beside it for papers).
from granjump.design import run_id as _run_id
from granjump.plots.cli import read_lab_points

PROFILES_RUN = _run_id({**config["defaults"], **config["figures"]["profiles_case"]})
LAB_POINTS = config["figures"]["lab_points"]
N_LAB_POINTS = len(read_lab_points(LAB_POINTS))  # the caption says how many

SUMMARY_FIGURES = {
    "fig4a_beta": ("beta", "Fig. 4a: Boussinesq coefficients"),
    "fig4b_earth_pressure": ("earth-pressure", "Fig. 4b: earth pressure coefficients"),
    "fig7_steepness": ("steepness", "Fig. 7: steepness"),
    "compressibility": ("compressibility", "Sec. 3.2: compressibility"),
}

FIGURES = [f"{RESULTS}/figures/{name}.png" for name in
           ("fig5_depth_ratio", "fig6_phase_diagram", *SUMMARY_FIGURES)]
FIGURES += [f"{RESULTS}/figures/fig3_profiles.png"] if PROFILES_RUN in RUNS else []


def _figure(name, label):
    return report(f"{RESULTS}/figures/{name}.png", caption=f"../report/{name}.rst", category="Figures",
                  labels={"figure": label})


rule fig3_profiles:
    input:
        f"{RESULTS}/runs/{PROFILES_RUN}/jump.nc",
    output:
        png=_figure("fig3_profiles", "Fig. 3: velocity profiles"),
        pdf=f"{RESULTS}/figures/fig3_profiles.pdf",
    params:
        run=PROFILES_RUN,
    log:
        f"{LOGS}/figures/fig3_profiles.log",
    shell:
        "{PYTHON:q} -m granjump plot profiles --jump {input:q} -o {output.png:q} > {log:q} 2>&1"


rule fig5_depth_ratio:
    input:
        summary=f"{RESULTS}/summary_points.csv",
        lab=LAB_POINTS,
    output:
        png=_figure("fig5_depth_ratio", "Fig. 5: depth ratio"),
        pdf=f"{RESULTS}/figures/fig5_depth_ratio.pdf",
    params:
        n_lab_points=N_LAB_POINTS,
    log:
        f"{LOGS}/figures/fig5_depth_ratio.log",
    shell:
        "{PYTHON:q} -m granjump plot depth-ratio --summary {input.summary:q} --lab {input.lab:q}"
        " -o {output.png:q} > {log:q} 2>&1"


rule fig6_phase_diagram:
    input:
        summary=f"{RESULTS}/summary_points.csv",
        runs=expand(f"{RESULTS}/runs/{{run}}/{{file}}", run=RUNS, file=("sim.nc", "jump.nc")),
    output:
        png=_figure("fig6_phase_diagram", "Fig. 6: phase diagram"),
        pdf=f"{RESULTS}/figures/fig6_phase_diagram.pdf",
    params:
        runs_dir=f"{RESULTS}/runs",
    log:
        f"{LOGS}/figures/fig6_phase_diagram.log",
    shell:
        "{PYTHON:q} -m granjump plot phase-diagram --summary {input.summary:q} --runs-dir {params.runs_dir:q}"
        " -o {output.png:q} > {log:q} 2>&1"


for _name, (_verb, _label) in SUMMARY_FIGURES.items():

    rule:
        name:
            _name
        input:
            f"{RESULTS}/summary_points.csv",
        output:
            png=_figure(_name, _label),
            pdf=f"{RESULTS}/figures/{_name}.pdf",
        params:
            figure=_verb,
        log:
            f"{LOGS}/figures/{_name}.log",
        shell:
            "{PYTHON:q} -m granjump plot {params.figure} --summary {input:q} -o {output.png:q} > {log:q} 2>&1"
