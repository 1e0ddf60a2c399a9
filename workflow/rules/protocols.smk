# The Case 2 protocol study (config key protocol_study): scenes that share one deposition and
# differ in the footing protocol, compared against the push speed (src/granular/studies/protocols.py).


rule protocol_study:
    input:
        ensembles=[ensemble_path(scene) for scene in protocol_scenes()],
        analyses=[study_path(f"{scene}/analysis.json") for scene in protocol_scenes()],
    output:
        table=report(
            study_path("tables/protocols.csv"),
            caption="../report/protocols.rst",
            category="Case 2 protocols",
            labels={"table": "protocols"},
        ),
        steps=report(
            study_path("tables/protocol_steps.csv"),
            caption="../report/protocol_steps.rst",
            category="Case 2 protocols",
            labels={"table": "speed steps (plateau)"},
        ),
        figure=report(
            study_path("figures/protocols.png"),
            caption="../report/protocols.rst",
            category="Case 2 protocols",
            labels={"figure": "state at the stop against the push speed"},
        ),
    log:
        study_path("logs/protocol_study.log"),
    params:
        scenes=protocol_scenes(),
        mean_diameter=lambda w: scene_simulation(protocol_scenes()[0])["mean_diameter"],
    threads: 1
    script:
        "../scripts/protocol_study.py"
