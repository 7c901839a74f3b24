"""actiondecomp: spatial + spatio-temporal decomposition of action matrices.

    import actiondecomp as ad
    res = ad.varpro(y, model, alpha0, alpha_bounds=None, c_bounds=None)
    fits = ad.fit_gaussians(zs, n_gaussians=6, c_bounds=(-1, 1))
    dec = ad.decompose(Y, n_components=3, n_gaussians=6, c_bounds=(-1, 1),
                       preprocessing=ad.Preprocessing(units="radians"),
                       fit=ad.FitOptions(n_random_starts=100))
    sb = ad.spatial_basis(Y, n_components=3)
    trial = ad.read_trial("jump.c3d")
    bundle = ad.simulate_cohort(seed=1)

Where is what.  In the workflow, a script ``workflow/scripts/R.py`` is run by the rule
``R``, which sits in the rule file of its step (``workflow/rules/``: ingest, decompose,
sweep, figures, stats, spm, compare, qc, summary, provenance).  In the library:

=========================  ==========================================================
step                       module
=========================  ==========================================================
read one capture file      ``importer`` (``trial.read_trial``; ``readers/`` per format,
                           ``segment``: the jump's cut, ``options``: import options)
import a manifest          ``importer.manifest`` (``import_manifest``); command ``cli``
trials on disk             ``bundle`` (``read_bundle``, ``write_bundle``)
simulated cohort           ``simulate`` (``simulate_cohort``, ``SimulationConfig``)
joint names, classes       ``conventions``; a study's populations: ``populations``
units, centring, scaling   ``preprocessing``
spatial basis (SVD)        ``spatial``
Gaussian (ST) fits         ``gaussians`` (``fit``: the search, ``cohort``: the cohort
                           estimator, ``options``: ``FitOptions``)
variable projection        ``varpro``, ``lm`` (the Levenberg-Marquardt loop)
decompose trials           ``decompose`` (``decompose``, ``decompose_many``); in
                           chunks of a cohort: ``chunked``
R^2 against N (Fig. 5)     ``sweep``
Figs 4-7                   ``figures``
figure style, saving       ``plotting`` (every figure: ``figures``, ``stats.spm_plot``,
                           ``stats.calibration_plot``, ``models.comparison_plot``,
                           ``realism``)
class tests                ``stats.class_tests`` (``compare_classes``, over
                           ``stats.design``, ``mixedlm``, ``mixed_model_tests``,
                           ``rank_tests``, ``bootstrap``, ``naive_tests``, ``results``,
                           ``report``, ``subsets``)
Fig. 7 densities           ``stats.kde``
discrimination             ``stats.discrimination``
calibration of the tests   ``stats.calibration`` (+ ``calibration_rates``,
                           ``calibration_plot``, ``calibration_cli``); seeds: ``seeds``
SPM of the curves          ``stats.spm`` (+ ``spm_report``, ``spm_plot``)
other temporal models      ``models`` (one module per model; ``comparison``,
                           ``comparison_plot``: its figure)
QC page                    ``qc``; realism of the simulation: ``realism``
command line               ``cli`` (``actiondecomp import|jumps|decompose|calibration``)
workflow plumbing          ``pipeline`` (config, atomic files, provenance, summary)
=========================  ==========================================================
"""

__version__ = "0.1.0"

# Every public name loads on first use: the workflow parses its config with parts
# of this package (actiondecomp.pipeline.study) and every job imports it, so
# importing the package itself must not load pandas, scipy or numba.
from ._lazy import keep_functions, lazy_names

_LAZY = {
    "Bundle": "bundle", "BundleError": "bundle", "read_bundle": "bundle", "read_trials_table": "bundle",
    "write_bundle": "bundle",
    "DEV_CLASSES": "conventions", "JOINTS": "conventions", "POPULATION_CLASS": "conventions",
    "POPULATIONS": "conventions",
    "Decomposition": "decompose", "decompose": "decompose", "decompose_many": "decompose",
    "decomposition_table": "decompose", "decomposition_prior": "decompose", "CohortPrior": "gaussians",
    "FitOptions": "gaussians", "STFit": "gaussians", "fit_gaussians": "gaussians", "gaussian_basis": "gaussians",
    "gaussian_widths": "gaussians",
    "Preprocessing": "preprocessing",
    "spatial_basis": "spatial",
    "VarproResult": "varpro", "varpro": "varpro",
    "Trial": "importer", "TrialImportError": "importer", "import_manifest": "importer", "read_trial": "importer",
    "read_jumps": "importer",
    "SimulationConfig": "simulate", "simulate_cohort": "simulate",
}

__getattr__, __dir__ = lazy_names(__name__, _LAZY, submodules=True)
keep_functions(__name__, ('decompose', 'varpro'))
