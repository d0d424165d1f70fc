"""Chinese and English words of every report: table headers, section titles, figure labels.

One catalogue, :data:`MESSAGES`, maps a key to its English and Chinese text. Keys of table
headers are the snake_case column names the analysis tables use (``ss``, ``contribution_pct``),
so :func:`translate_columns` turns any of those tables into what a Chinese or English reader
expects. Chinese terms follow the orthogonal-design textbooks (方差来源, 平方和, 自由度, 均方,
F 值, 显著性, 贡献率, 极差, 最优水平, 表头设计 ...). Keys in ``{braces}`` are filled by
:func:`tr`.

Examples
--------
>>> tr("ss", "zh"), tr("ss", "en")
('平方和', 'SS')
>>> tr("mean_of", "zh", response="rms_x")
'rms_x 均值'
>>> html_lang("zh")
'zh-CN'
"""

from __future__ import annotations

import unicodedata
from collections.abc import Mapping
from types import MappingProxyType
from typing import Literal

import pandas as pd

from shearer_doe.errors import InvalidParameterError

__all__ = [
    "LANGS",
    "LANG_ENV",
    "MESSAGES",
    "VALUE_KEYS",
    "Lang",
    "Message",
    "catalogue",
    "check_lang",
    "default_lang",
    "display_width",
    "format_p",
    "html_lang",
    "msg",
    "pad",
    "point_label",
    "pool_rule_label",
    "pooled_title",
    "response_label",
    "say",
    "say_cells",
    "tr",
    "translate_columns",
    "translate_values",
]

Lang = Literal["en", "zh"]
LANGS: tuple[str, ...] = ("en", "zh")
_HTML_LANG = {"en": "en", "zh": "zh-CN"}

# key: (English, Chinese)
_TABLE = {
    # ANOVA (方差分析表)
    "source": ("Source", "方差来源"),
    "role": ("Role", "类型"),
    "ss": ("SS", "平方和"),
    "df": ("df", "自由度"),
    "ms": ("MS", "均方"),
    "f": ("F", "F 值"),
    "p": ("p", "P 值"),
    "mark": ("Significance", "显著性"),
    "pooled": ("Pooled", "并入误差"),
    "f_crit_05": ("F0.05", "F₀.₀₅"),
    "f_crit_01": ("F0.01", "F₀.₀₁"),
    "contribution_pct": ("Contribution (%)", "贡献率 (%)"),
    "rho_pct": ("ρ (%)", "纯贡献率 ρ (%)"),
    "error": ("Error", "误差"),
    "e1": ("Error e1 (empty columns)", "误差 e₁（空列）"),
    "e2": ("Error e2 (replicates)", "误差 e₂（重复）"),
    "total": ("Total", "总和"),
    # range analysis (极差分析表)
    "column": ("Column", "列号"),
    "factor": ("Factor", "因素"),
    "interaction": ("Interaction", "交互作用"),
    "empty": ("Empty column", "空列"),
    "level": ("Level", "水平"),
    "n": ("n", "观测数"),
    "K": ("K (sum)", "K（水平和）"),
    "k": ("k (mean)", "k（水平均值）"),
    "R": ("Range R", "极差 R"),
    "R_K": ("Range of K", "极差 R（由 K）"),
    "rank": ("Rank", "主次顺序"),
    "best_level": ("Best level", "最优水平"),
    # plan (试验方案)
    "experiment_name": ("Experiment", "试验名称"),
    "array": ("Orthogonal array", "正交表"),
    "run": ("Run", "试验号"),
    "std_order": ("Standard order", "标准顺序"),
    "order": ("Run order", "试验顺序"),
    "replicate": ("Replicate", "重复"),
    "block": ("Block", "区组"),
    "recording": ("Recording", "记录文件"),
    "unit": ("Unit", "单位"),
    "response": ("Response", "试验指标"),
    "value": ("Value", "数值"),
    # prediction (最优方案)
    "terms": ("Terms", "所含效应"),
    "mean": ("Mean", "均值"),
    "prediction": ("Predicted value", "预测值"),
    "n_eff": ("Effective replications n_eff", "有效重复数 n_e"),
    "ci_low": ("CI lower", "置信下限"),
    "ci_high": ("CI upper", "置信上限"),
    "confirmation_runs": ("Confirmation runs", "验证试验次数"),
    "standard_error": ("Standard error", "标准误差"),
    "warnings": ("Notes", "注意"),
    # effect sizes and Lenth (效应量, Lenth 法)
    "eta_sq": ("η²", "η²"),
    "partial_eta_sq": ("Partial η²", "偏 η²"),
    "omega_sq": ("ω²", "ω²"),
    "partial_omega_sq": ("Partial ω²", "偏 ω²"),
    "contrast": ("Contrast", "对比"),
    "effect": ("Effect", "效应"),
    "abs_effect": ("|Effect|", "效应绝对值"),
    "t_pse": ("Pseudo t", "伪 t 值"),
    "p_pse": ("Pseudo p", "伪 P 值"),
    "pse": ("PSE", "伪标准误 PSE"),
    "me": ("Margin of error ME", "边际误差 ME"),
    "sme": ("Simultaneous margin SME", "联合边际误差 SME"),
    "lenth_df": ("df (m/3)", "自由度 (m/3)"),
    "active_me": ("Beyond ME", "超出 ME"),
    "active_sme": ("Beyond SME", "超出 SME"),
    "half_normal_quantile": ("Half-normal quantile", "半正态分位数"),
    # spectra (频谱)
    "boot": ("Boot", "滑靴"),
    "point": ("Point", "测点"),
    "axis": ("Axis", "方向"),
    "band": ("Band", "频带"),
    "nominal_hz": ("Nominal frequency (Hz)", "标称频率 (Hz)"),
    "center_hz": ("Centre frequency (Hz)", "中心频率 (Hz)"),
    "low_hz": ("Lower edge (Hz)", "下限频率 (Hz)"),
    "high_hz": ("Upper edge (Hz)", "上限频率 (Hz)"),
    "n_bins": ("Bins", "谱线数"),
    "band_power": ("Band power", "频带功率"),
    "level_db": ("Band level (dB)", "频带级 (dB)"),
    "frequency_hz": ("Frequency (Hz)", "频率 (Hz)"),
    "density": ("PSD", "功率谱密度"),
    # theory against experiment (理论与试验对比)
    "simulated": ("Simulated", "仿真值"),
    "measured": ("Measured", "试验值"),
    "difference": ("Difference", "差值"),
    "relative_error_pct": ("Relative error (%)", "相对误差 (%)"),
    "n_runs": ("Runs", "试验次数"),
    "pearson_r": ("Pearson r", "相关系数 r"),
    "pearson_p": ("p of r", "r 的 P 值"),
    "mean_abs_relative_error_pct": ("Mean |relative error| (%)", "平均相对误差 (%)"),
    "max_abs_relative_error_pct": ("Max |relative error| (%)", "最大相对误差 (%)"),
    "rmse": ("RMSE", "均方根误差"),
    "bias": ("Mean difference", "平均偏差"),
    "n_factors": ("Factors", "因素数"),
    "spearman_rho": ("Spearman ρ", "Spearman 秩相关系数"),
    "spearman_p": ("p of ρ", "Spearman P 值"),
    "kendall_tau": ("Kendall τ", "Kendall 秩相关系数"),
    "kendall_p": ("p of τ", "Kendall P 值"),
    "top_simulated": ("Main factor (simulated)", "主要因素（仿真）"),
    "top_measured": ("Main factor (measured)", "主要因素（试验）"),
    "same_top": ("Same main factor", "主要因素一致"),
    "significant_simulated": ("Significant (simulated)", "显著因素（仿真）"),
    "significant_measured": ("Significant (measured)", "显著因素（试验）"),
    "same_significant": ("Same significant factors", "显著因素一致"),
    # provenance (数据来源)
    "package_versions": ("Package versions", "软件版本"),
    "input_hashes": ("Input files (SHA-256)", "输入文件（SHA-256）"),
    "seed": ("Seed", "随机种子"),
    "parameter_set": ("Model parameter set", "模型参数集"),
    "processing_settings": ("Processing settings", "信号处理设置"),
}

_SECTIONS = {
    "report_title": ("Experiment report: {name}", "试验报告：{name}"),
    "sec_experiment": ("The experiment", "试验概况"),
    "sec_assignment": ("Column assignment", "表头设计"),
    "sec_run_table": ("Run table", "试验方案"),
    "sec_range": ("Range analysis", "极差分析"),
    "sec_anova": ("Analysis of variance", "方差分析"),
    "sec_anova_pooled": ("Analysis of variance, pooled ({rule})", "方差分析（合并误差，{rule}）"),
    "sec_contribution_map": ("Which factor drives which response", "各因素对各指标的贡献率"),
    "sec_main_effects": ("Main effects", "因素水平趋势图"),
    "sec_psd_by_level": ("Mean PSD at each level", "各水平下的平均功率谱"),
    "sec_time_history": ("Time history", "时域波形"),
    "sec_spectrogram": ("Spectrogram", "时频图"),
    "sec_optimum": ("Optimum and predicted response", "最优方案及指标预测"),
    "sec_sn": ("Signal-to-noise ratio", "信噪比分析"),
    "sec_lenth": ("Lenth's pseudo standard error", "Lenth 伪标准误检验"),
    "sec_half_normal": ("Half-normal plot of effects", "效应半正态图"),
    "sec_effect_sizes": ("Effect sizes", "效应量"),
    "sec_spectral_ranking": ("Spectral factor ranking", "频带因素排序"),
    "sec_theory_experiment": ("Theory against experiment", "理论与试验对比"),
    "sec_standard_errors": ("Standard errors of simulated responses", "仿真指标的标准误差"),
    "sec_provenance": ("Provenance", "数据来源与可追溯信息"),
    "sec_notes": ("Notes", "注意事项"),
}

_LABELS = {
    "mean_of": ("mean of {response}", "{response} 均值"),
    "main_effects_title": ("Main effects: {response}", "因素水平趋势图：{response}"),
    "range_title": ("Range analysis: {response}", "极差分析：{response}"),
    "contribution_axis": ("contribution (% of SS_T)", "贡献率（占总平方和 %）"),
    "contribution_title": ("Percent contribution", "贡献率"),
    "interaction_title": ("Interaction {source}", "交互作用 {source}"),
    "heatmap_title": ("Which factor drives which response", "各因素对各指标的贡献率"),
    "band_heatmap_title": (
        "Contribution by frequency band: {group}",
        "各频带的因素贡献率：{group}",
    ),
    "half_normal_title": ("Half-normal plot: {response}", "效应半正态图：{response}"),
    "pse_line": ("PSE reference line", "PSE 参考线"),
    "psd_axis": ("PSD ({unit})", "功率谱密度 ({unit})"),
    "time_axis": ("time (s)", "时间 (s)"),
    "acceleration_axis": ("acceleration ({unit})", "加速度 ({unit})"),
    "spectrogram_db_axis": ("PSD level (dB re 1 {unit})", "功率谱密度级 (dB re 1 {unit})"),
    "time_history_title": (
        "Time history: run {run}, {point}",
        "时域波形：第 {run} 号试验，{point}",
    ),
    "spectrogram_title": ("Spectrogram: run {run}, {point}", "时频图：第 {run} 号试验，{point}"),
    "steady_window_note": (
        "Run {run}, steady window {t0:.2f}–{t1:.2f} s of the recording (mean removed); "
        "spectrogram: Hann window, {nperseg} samples, 50 % overlap.",
        "第 {run} 号试验，记录中的稳态段 {t0:.2f}–{t1:.2f} s（已去均值）；"
        "时频图：汉宁窗，每段 {nperseg} 点，重叠 50%。",
    ),
    "run_seeds": ("Seed of every run", "各次试验的随机种子"),
    "marks_legend": ("** p < 0.01, * p < 0.05", "** 高度显著 (p < 0.01)，* 显著 (p < 0.05)"),
    "pooled_legend": ("△ pooled into the error", "△ 并入误差"),
    "simulated_vs_measured": (
        "simulated against measured: {response}",
        "仿真值与试验值：{response}",
    ),
    "saturated_note": (
        "Saturated design: no error degrees of freedom, so F and p cannot be computed; "
        "see Lenth's pseudo standard error below.",
        "饱和设计：误差自由度为 0，无法计算 F 值与 P 值；请参见下方的 Lenth 伪标准误检验。",
    ),
    "missing_font_note": (
        "No CJK font found: Chinese text in figures is shown as boxes.",
        "未找到中文字体：图中的中文将显示为方框。",
    ),
}

# textbook tables (issue #21, analysis): the 直观分析表, the 二元表, missing runs, the
# prediction of the least-squares model, power and sample size
_TEXTBOOK = {
    "n_expected": ("n (complete table)", "应有观测数"),
    "sum": ("Sum", "和"),
    "tb_title": ("Range analysis table: {response} ({goal})", "直观分析表：{response}（{goal}）"),
    "goal_smaller": ("smaller is better", "望小"),
    "goal_larger": ("larger is better", "望大"),
    "goal_nominal": ("nominal is best", "望目"),
    "tb_column_no": ("Column", "列号"),
    "tb_factor_row": ("Factor", "因素"),
    "tb_run": ("Run", "试验号"),
    "tb_result": ("Result {response}", "试验结果 {response}"),
    "tb_empty": ("empty", "空列"),
    "tb_R_k": ("R (range of k)", "R（k 的极差）"),
    "tb_R_K": ("R (range of K)", "R（K 的极差）"),
    "tb_order": ("Order of importance", "主次顺序"),
    "tb_optimum": ("Optimum", "最优方案"),
    "tb_levels_of": ("{factor}: {levels}", "{factor}：{levels}"),
    "tb_level_table": ("Levels", "因素水平"),
    "tb_no_optimum": (
        "no optimum: a nominal goal needs a target",
        "望目特性未给目标值，不给出最优方案",
    ),
    "tb_fewer": (
        "K and k marked † rest on fewer results than the complete table: {detail}",
        "标 † 的 K、k 所依据的试验结果少于完整正交表：{detail}",
    ),
    "tb_fewer_item": (
        "{column} level {level}: {n} of {n_expected}",
        "{column} 第 {level} 水平 {n}/{n_expected}",
    ),
    "tb_missing_run": ("run {run} has no result", "第 {run} 号试验无结果"),
    "tb_missing_replicate": (
        "run {run}, replicate {rep} has no result",
        "第 {run} 号试验第 {rep} 次重复无结果",
    ),
    "tb_from_two_way": (
        "{factors} from the best cell of the two-way table of {source} "
        "({source} ranks above {weaker})",
        "{factors} 的水平由 {source} 二元表的最优搭配确定（{source} 比 {weaker} 重要）",
    ),
    "tb_from_cells": (
        "{source} has no column (read from its two-way table): its factors' levels come from "
        "the best cell of its two-way table",
        "{source} 无单独的列（由二元表分析）：其两因素的水平由二元表的最优搭配确定",
    ),
    "tb_from_model": (
        "{factors} from the best cell of the least-squares model of {sources} (their two-way "
        "tables disagree on {shared})",
        "{factors} 的水平由 {sources} 的最小二乘模型的最优搭配确定"
        "（各二元表对 {shared} 的结论不一致）",
    ),
    "tb_R_convention": (
        "R is the range of the level means k (Minitab's Delta); {note}",
        "R 为各水平均值 k 的极差；{note}",
    ),
    "tb_R_K_convention": (
        "R is the range of the level sums K, as the cited textbook prints it",
        "R 为各水平之和 K 的极差（与所引教材一致）",
    ),
    "tb_mixed_levels": (
        "the columns have different numbers of levels: compare R of k, not of K",
        "各列水平数不同：应比较 k 的极差，而非 K 的极差",
    ),
    "tb_two_way_title": ("Two-way table of {source}: {response}", "{source} 二元表：{response}"),
    "tb_two_way_sums": ("Sums of the results", "试验结果之和"),
    "tb_two_way_means": ("Means of the results", "试验结果平均值"),
    "tb_two_way_counts": ("Results per cell", "各搭配的试验结果数"),
    "tb_best_cell": (
        "best cell [ ]: {cell} (mean {mean})",
        "最优搭配 [ ]：{cell}（平均值 {mean}）",
    ),
    "tb_no_best_cell": (
        "no best cell: a nominal goal needs a target",
        "望目特性未给目标值，无最优搭配",
    ),
    "sheet_range_table": ("Range analysis", "直观分析"),
    "sheet_two_way": ("Two-way tables", "二元表"),
    # power and sample size (功效与样本量)
    "power_title": ("Power of the F test per factor: {design}", "各因素 F 检验的功效：{design}"),
    "power": ("Power", "功效"),
    "n_levels": ("Levels", "水平数"),
    "error_df": ("Error df", "误差自由度"),
    "noncentrality": ("Noncentrality λ", "非中心参数 λ"),
    "n_per_level": ("Results per level", "每水平试验结果数"),
    "replicates_for_08": ("Replicates for power 0.8", "功效 0.8 所需重复数"),
    "replicates_for_09": ("Replicates for power 0.9", "功效 0.9 所需重复数"),
    "power_convention": (
        "Minitab's convention: two level means delta = {delta} apart, the others at their "
        "midpoint (the least favourable configuration); sigma = {sigma}, alpha = {alpha}",
        "Minitab 约定：两个水平均值相差 delta = {delta}，其余水平位于其中点（最不利构形）；"
        "sigma = {sigma}，alpha = {alpha}",
    ),
    "power_no_error_df": (
        "the planned array has no error df: no F test, so no power (add empty columns or "
        "replicates)",
        "所选正交表没有误差自由度：无法做 F 检验，也就没有功效（请留空列或增加重复）",
    ),
}


# Chinese loop (issue #21): the run sheet, notes and warnings, CLI errors, labels
_LOOP = {
    # the run sheet of plan.xlsx (试验记录表) and its sheets
    "sheet_run_sheet": ("Run sheet", "试验记录表"),
    "sheet_plan": ("Plan", "试验方案"),
    "sheet_assignment": ("Assignment", "表头设计"),
    "sheet_levels": ("Levels", "因素水平表"),
    "sheet_responses": ("Responses", "试验指标"),
    "rs_experiment": ("Experiment", "试验名称"),
    "rs_array": ("Array", "正交表"),
    "rs_runs": ("Runs", "试验次数"),
    "rs_seed": ("Seed", "随机种子"),
    "rs_spec_file": ("Spec file", "试验方案文件"),
    "rs_run": ("run", "试验号"),
    "rs_order": ("order", "执行顺序"),
    "rs_replicate": ("replicate", "重复"),
    "rs_recording": ("recording", "记录文件"),
    "rs_result": ("result", "试验结果"),
    "rs_done": ("done", "完成"),
    "rs_date": ("date", "日期"),
    "rs_operator": ("operator", "操作人"),
    "rs_notes": ("notes", "备注"),
    "rs_goal": ("goal", "指标要求"),
    "rs_levels": ("levels", "水平数"),
    "plan_title": (
        "experiment {name}: {array}, {runs} runs, {error_df} error df",
        "试验 {name}：{array}，{runs} 次试验，误差自由度 {error_df}",
    ),
    "plan_why": ("why: {reason}", "选表理由：{reason}"),
    "rs_goal_smaller": ("smaller", "望小"),
    "rs_goal_larger": ("larger", "望大"),
    "rs_goal_nominal": ("nominal", "望目"),
    # where a hand edit broke the plan: a cell of a workbook or a line of a CSV
    "where_cell": (
        "sheet {sheet}, row {row}, column {col} ({header})",
        "工作表“{sheet}”第 {row} 行 {col} 列（{header}）",
    ),
    "where_line": ("line {line}, column {header!r}", "第 {line} 行“{header}”列"),
    "where_sheet": ("sheet {sheet}", "工作表“{sheet}”"),
    "where_table": ("the table", "表中"),
    "err_level_not_in_spec": (
        "{path}: {where}: {value!r} is not a level of {factor} (levels {levels}).",
        "{path}：{where}：“{value}”不是因素 {factor} 的水平（水平为 {levels}）。",
    ),
    "err_changed_design_cell": (
        "{path}: {where}: run {run} is planned at {planned!r} ({plan_where}); found {value!r}: "
        "the design cells must stay as shearer-doe plan wrote them.",
        "{path}：{where}：第 {run} 号试验按方案应为“{planned}”（{plan_where}），实为“{value}”："
        "设计列须保持 shearer-doe plan 写出时的内容。",
    ),
    "err_code_not_in_array": (
        "{path}: {where}: {value!r} does not match {array} (row {std_order} has {expected} in "
        "column {column}): the design cells must stay as shearer-doe plan wrote them.",
        "{path}：{where}：“{value}”与正交表 {array} 不符（第 {std_order} 行第 {column} 列应为 "
        "{expected}）：设计列须保持 shearer-doe plan 写出时的内容。",
    ),
    "err_level_code_mismatch": (
        "{path}: {where}: run {run} is at {value!r} but its design column {coded} (code {code}) "
        "is {expected!r} in the other runs: the design cells must stay as shearer-doe plan "
        "wrote them.",
        "{path}：{where}：第 {run} 号试验为“{value}”，而其设计列 {coded}（代码 {code}）在其他试验中"
        "为“{expected}”：设计列须保持 shearer-doe plan 写出时的内容。",
    ),
    "err_level_code_levels": (
        "{path}: {where}: run {run} is at {value!r} but its design column {coded} has code "
        "{code}, which is {expected!r} (levels sheet): the design cells must stay as "
        "shearer-doe plan wrote them.",
        "{path}：{where}：第 {run} 号试验为“{value}”，而其设计列 {coded} 的代码 {code} 对应"
        "“{expected}”（因素水平表）：设计列须保持 shearer-doe plan 写出时的内容。",
    ),
    "err_run_missing": (
        "{path}: {where}: run {run} is missing (the plan has runs 1..{n_runs}); keep every run's "
        "row and leave the result empty for a run without a result.",
        "{path}：{where}：缺少第 {run} 号试验（方案共 1..{n_runs} 号）；请保留每次试验的行，"
        "无结果的试验留空即可。",
    ),
    "err_run_twice": (
        "{path}: {where}: run {run} appears again (first in row {first}); "
        "expected one row per run.",
        "{path}：{where}：第 {run} 号试验重复出现（首次在第 {first} 行）；每次试验只应有一行。",
    ),
    "err_run_unknown": (
        "{path}: {where}: {value!r} is not a run of the plan (runs 1..{n_runs}).",
        "{path}：{where}：“{value}”不是方案中的试验号（1..{n_runs}）。",
    ),
    "err_not_a_number": (
        "{path}: {where}: expected a number; got {value!r}.",
        "{path}：{where}：应为数值，实为“{value}”。",
    ),
    "err_no_results": (
        "{path}: {where}: no result typed in (columns {columns} are empty).",
        "{path}：{where}：尚未填写任何试验结果（{columns} 列为空）。",
    ),
    "err_missing_column": (
        "{path}: {where}: column {header!r} is missing; expected the columns {expected}.",
        "{path}：{where}：缺少“{header}”列；应有的列为 {expected}。",
    ),
    "err_not_a_run_sheet": (
        "{path}: not a workbook written by `shearer-doe plan` (no sheet {sheets}); give "
        "a table with `columns`, or the plan.xlsx that shearer-doe plan wrote.",
        "{path}：不是 `shearer-doe plan` 写出的工作簿（没有工作表 {sheets}）；请给出表格并指定 "
        "`columns`，或给出 shearer-doe plan 写出的 plan.xlsx。",
    ),
    "err_no_result_column": (
        "{path}: no result column: add one column per response (numbers) to the plan.",
        "{path}：没有试验结果列：请在方案表中为每个试验指标加一列（数值）。",
    ),
    "err_old_xls": (
        "{path}: an Excel 97-2003 workbook (.xls); save it as .xlsx or CSV and try again.",
        "{path}：这是 Excel 97-2003 工作簿（.xls）；请另存为 .xlsx 或 CSV 后重试。",
    ),
    "err_workbook": (
        "{path}: not a readable .xlsx workbook ({reason}).",
        "{path}：无法读取的 .xlsx 工作簿（{reason}）。",
    ),
    # common CLI errors (io.config, io.tables, pipeline.workflow, cli.analyze, report)
    "err_no_such_file": ("{path}: no such file.", "{path}：文件不存在。"),
    "err_no_such_folder": ("{path}: no such folder{hint}.", "{path}：文件夹不存在{hint}。"),
    "err_toml_syntax": (
        "{path}: TOML syntax error: {reason}.",
        "{path}：TOML 语法错误：{reason}。",
    ),
    "err_not_utf8": (
        "{path}: line {line}: not UTF-8 text ({reason}).{hint}",
        "{path}：第 {line} 行不是 UTF-8 文本（{reason}）。{hint}",
    ),
    "hint_gbk_toml": (
        " It looks like GBK/GB18030 (ANSI on Chinese Windows): save it as UTF-8.",
        "看起来是 GBK/GB18030 编码（中文 Windows 的 ANSI）：请另存为 UTF-8。",
    ),
    "err_unknown_key": (
        "{path}: unknown key `{key}`; allowed keys are {allowed}.",
        "{path}：未知的键 `{key}`；允许的键为 {allowed}。",
    ),
    "err_missing_key": ("{path}: missing key `{key}`.", "{path}：缺少键 `{key}`。"),
    "err_missing_factors": (
        "{path}: missing key `factors` (one [[factors]] table per factor).",
        "{path}：缺少键 `factors`（每个因素一个 [[factors]] 表）。",
    ),
    "err_key_type": (
        "{path}: `{key}` must be {what}; got {value!r}.",
        "{path}：`{key}` 应为 {what}；实为 {value!r}。",
    ),
    "err_in_file": ("{path}: {message}", "{path}：{message}"),
    "err_empty_table": (
        "{path}: empty file, expected a header row and one row per run.",
        "{path}：空文件；应有一行表头，每次试验一行。",
    ),
    "err_no_rows": (
        "{path}: the table has a header but no rows.",
        "{path}：表格只有表头，没有数据行。",
    ),
    "err_header_names": (
        "{path}: header must name every column once; got {columns}.",
        "{path}：表头须给每列一个不重复的名称；实为 {columns}。",
    ),
    "err_columns_not_found": (
        "{path}: column(s) {missing} not found; the table has {shown}.",
        "{path}：找不到列 {missing}；表中的列为 {shown}。",
    ),
    "err_design_columns_not_found": (
        "design column(s) {missing} not found; the table has {columns}.",
        "找不到设计列 {missing}；表中的列为 {columns}。",
    ),
    "err_line_not_a_number": (
        "{path}: line {line}, column {column!r}: expected a finite number; got {value!r}.",
        "{path}：第 {line} 行“{column}”列：应为有限数值，实为 {value!r}。",
    ),
    "err_run_again_line": (
        "{path}: line {line}: run {run!r} appears again (first on line {first}); "
        "expected one row per run.",
        "{path}：第 {line} 行：试验号 {run!r} 重复出现（首次在第 {first} 行）；"
        "每次试验只应有一行。",
    ),
    "err_analyze_usage": (
        "give TABLE.csv with --columns A,B,... (or --plan and --responses).",
        "请给出 TABLE.csv 并用 --columns A,B,... 指定设计列（或用 --plan 与 --responses）。",
    ),
    "err_analyze_either": (
        "use either TABLE.csv --columns ... or --plan PLAN.csv --responses RESPONSES.csv.",
        "请二选一：TABLE.csv --columns ...，或 --plan PLAN.csv --responses RESPONSES.csv。",
    ),
    "err_one_of_response": (
        "give exactly one of `response` and `replicates`.",
        "`response` 与 `replicates` 须且只须给出其一。",
    ),
    "err_report_folder": (
        "{path}: {missing} missing; expected an output folder of `shearer-doe run`, "
        "`shearer-doe ingest` or `shearer-doe analyze -o`.",
        "{path}：缺少 {missing}；应为 `shearer-doe run`、`shearer-doe ingest` 或 "
        "`shearer-doe analyze -o` 的输出文件夹。",
    ),
    "err_compare_analysis_folder": (
        "{path}: an `analyze -o` folder has no recordings to compare; give `compare` with "
        "folders of `run` or `ingest`.",
        "{path}：`analyze -o` 的文件夹没有可对比的记录；"
        "`compare` 请用 `run` 或 `ingest` 的文件夹。",
    ),
    "cli_error": ("error: {message}", "错误：{message}"),
    "note_label": ("note", "注"),
    "cli_wrote": ("wrote {path}", "已写出 {path}"),
    "cli_wrote_report": (
        "wrote {n} files to {folder} (open {index})",
        "已在 {folder} 写出 {n} 个文件（请打开 {index}）",
    ),
    "cli_report": ("report: {path}", "报告：{path}"),
    "cli_report_also": (
        "also {md}, {xlsx} and figures in {fig}",
        "另有 {md}、{xlsx}，图在 {fig}",
    ),
    # notes and warnings of an analysis (analysis.anova, .summary, .prediction, report)
    "note_unbalanced": (
        "cell counts are not proportional (missing runs?): SS from OLS type 2, "
        "K-sum formulas not used",
        "各列水平组合的次数不成比例（有缺失试验？）：平方和按最小二乘（第 II 类）计算，"
        "未用 K 值公式",
    ),
    "note_ols": (
        "sums of squares by least squares (type II, statsmodels OLS) on the {n} results there "
        "are; error df {error_df}{fewer}",
        "平方和按最小二乘（第 II 类，statsmodels OLS）由现有的 {n} 个试验结果计算；"
        "误差自由度 {error_df}{fewer}",
    ),
    "note_ols_fewer_df": (" instead of {complete}", "（完整表为 {complete}）"),
    "note_sn_partial": (
        "S/N not computed: some runs miss part of their replicates",
        "部分试验缺少重复结果，不计算信噪比",
    ),
    "note_terms_added": (
        "{terms} enter(s) the model with the retained interaction(s) (least-squares model of "
        "the retained terms)",
        "{terms} 随所保留的交互作用进入模型（所保留效应的最小二乘模型）",
    ),
    "note_fewer_observations": ("{parts}", "{parts}"),
    "note_saturated": (
        "saturated design: no error df, so only SS and % are reported; "
        "pool small effects (pool 'pool-half', for example) or add empty columns/replicates",
        "饱和设计：误差自由度为 0，只给出平方和与贡献率；"
        "请将小效应并入误差（例如 pool-half 规则），"
        "或增加空列、重复试验",
    ),
    "note_pooled": (
        "pooled by rule {rule!r}: {sources}; pooling after seeing the data biases F upward, "
        "so both tables are shown",
        "按“{rule}”并入误差：{sources}；看过数据后再并入会使 F 值偏大，故两张方差分析表都列出",
    ),
    "note_pooled_nothing": (
        "pooled by rule {rule!r}: nothing; pooling after seeing the data biases F upward, "
        "so both tables are shown",
        "按“{rule}”没有可并入误差的效应，方差分析表不变",
    ),
    "note_pooled_no_df": ("the pooled table still has no error df", "并入后仍无误差自由度"),
    "note_no_range": (
        "K, k, R and the prediction are not reported from unbalanced data",
        "数据不均衡，不给出 K、k、R 与预测值",
    ),
    "note_interaction_skipped": (
        "{source}: a factor is already set by another interaction; skipped",
        "{source}：其中的因素已由另一交互作用确定，未计入",
    ),
    "note_no_ci": (
        "no error df: no confidence interval (pool small effects)",
        "无误差自由度，无法给出置信区间（请将小效应并入误差）",
    ),
    "note_prediction_is_mean": (
        "no source is significant at alpha = {alpha}: the prediction is the mean",
        "在 α = {alpha} 下无显著因素：预测值即总平均值",
    ),
    "note_negative_prediction": (
        "predicted mean {mean:.4g} is negative for a response that is never negative: outside "
        "the feasible range; use S/N or a log transform",
        "预测均值 {mean:.4g} 为负，而该指标从不为负：超出可行范围；请改用信噪比或对数变换",
    ),
    "note_outside_observed": (
        "predicted mean {mean:.4g} lies outside the observed range [{lo:.4g}, {hi:.4g}]",
        "预测均值 {mean:.4g} 超出观测范围 [{lo:.4g}, {hi:.4g}]",
    ),
    "note_spectral_needs_complete": (
        "spectral factor ranking needs every run of an unreplicated plan",
        "频带因素排序需要无重复方案的全部试验",
    ),
    "note_nothing_pooled": (
        "Nothing was pooled by rule {rule}: the table above is final.",
        "按“{rule}”没有效应并入误差，上表即为最终结果。",
    ),
    "note_many_responses": (
        "{n} responses: per-response figures are left out (more than {limit}); the tables and "
        "the heat map below hold every number.",
        "共 {n} 个指标：超过 {limit} 个，不再逐个绘图；下方的表格与热图包含全部数值。",
    ),
    "pool_none": ("none", "不并入"),
    "pool_ms-below-error": ("ms-below-error", "均方不大于误差均方者并入"),
    "pool_f-below-2": ("f-below-2", "F < 2 者并入"),
    "pool_pool-half": ("pool-half", "并入至误差自由度约占一半"),
    "pool_manual": ("manual: {sources}", "手动并入：{sources}"),
    "nothing": ("nothing", "无"),
    # the printed analysis (analyze) and the analysis pages (analyze -o)
    "title_response": (
        "== response {response} (goal: {goal}; SS by {method})",
        "== 试验指标 {response}（{goal}；平方和算法：{method}）",
    ),
    "title_range": ("range analysis", "极差分析"),
    "title_anova": ("ANOVA", "方差分析"),
    "title_anova_pooled": ("ANOVA pooled ({rule})", "方差分析（并入误差：{rule}）"),
    "title_prediction": ("Prediction at the optimum", "最优方案及预测值"),
    "title_sn": ("S/N ({kind})", "信噪比（{kind}）"),
    "title_many": (
        "{n} responses; percent contribution (SS/SS_T):",
        "共 {n} 个试验指标；各因素贡献率（SS/SS_T，%）：",
    ),
    "title_analysis_page": ("Factor analysis: {source}", "因素分析：{source}"),
    "title_simulated": ("Simulated {name}", "仿真：{name}"),
    "method_k-sums": ("k-sums", "K 值公式"),
    "method_ols-type2": ("ols-type2", "最小二乘（第 II 类）"),
    "prediction_line": (
        "prediction at {at}: {mean} (n_eff {n_eff}){ci}",
        "最优方案 {at} 的预测值：{mean}（有效重复数 n_e = {n_eff}）{ci}",
    ),
    "prediction_ci": (
        "; {pct}% CI [{low}, {high}], confirmation ({runs} run(s)) [{c_low}, {c_high}]",
        "；{pct}% 置信区间 [{low}, {high}]，验证试验（{runs} 次）[{c_low}, {c_high}]",
    ),
    "the_mean": ("the mean", "总平均值"),
    "page_tables": ("Tables", "表格"),
    "tab_anova": ("anova", "方差分析"),
    "tab_anova_pooled": ("anova_pooled", "方差分析（并入误差）"),
    "tab_range": ("range", "极差分析"),
    "tab_ranking": ("ranking", "因素主次与最优水平"),
    "tab_sn_anova": ("sn_anova", "信噪比方差分析"),
    "tab_prediction": ("prediction", "最优方案预测"),
    "tab_two_way": ("two_way", "二元表（长表）"),
    "tab_contribution_matrix": ("contribution_matrix", "贡献率矩阵"),
    "contribution_matrix_heading": ("Contribution matrix", "贡献率矩阵"),
    "confirmation_ci_low": ("Confirmation CI lower", "验证试验置信下限"),
    "confirmation_ci_high": ("Confirmation CI upper", "验证试验置信上限"),
    "levels": ("Levels", "水平组合"),
    "goal": ("Goal", "指标要求"),
    "kind_table": ("typed-in table", "录入的试验数据表"),
    "kind_plan": ("plan with results", "方案及试验结果"),
    # responses and measuring points (前导向滑靴 X 向 RMS)
    "point_front_guide": ("front guide boot", "前导向滑靴"),
    "point_rear_guide": ("rear guide boot", "后导向滑靴"),
    "point_front_flat": ("front flat boot", "前平滑靴"),
    "point_rear_flat": ("rear flat boot", "后平滑靴"),
    "point_body": ("body", "机身"),
    "axis_label": ("{axis}", "{axis} 向"),
    "point_axis": ("{point} {axis}", "{point} {axis}"),
    "metric_response": ("{point} {metric}", "{point} {metric}"),
    "metric_rms": ("RMS", "RMS"),
    "metric_peak": ("peak", "峰值"),
    "metric_rms_raw": ("RMS (raw)", "RMS（含直流）"),
    "metric_mean": ("mean", "均值"),
    "metric_peak_to_peak": ("peak to peak", "峰峰值"),
    "metric_crest_factor": ("crest factor", "峰值因子"),
    "metric_kurtosis": ("kurtosis", "峭度"),
    "metric_skewness": ("skewness", "偏度"),
    "metric_impulse_factor": ("impulse factor", "脉冲因子"),
    "metric_shape_factor": ("shape factor", "波形因子"),
    "metric_clearance_factor": ("clearance factor", "裕度因子"),
    "metric_dominant_hz": ("dominant frequency", "主频"),
    "metric_velocity_rms_m_s": ("velocity RMS", "速度 RMS"),
    "metric_level_db": ("level", "振级"),
    "metric_stick_fraction": ("stick fraction", "黏滞时间比"),
    "metric_stick_slip_hz": ("stick-slip frequency", "黏滑频率"),
    "metric_slip_velocity_amplitude_m_s": ("slip velocity amplitude", "滑移速度幅值"),
    "se_of": ("standard error of {response}", "{response} 的标准误差"),
    "se_per_run": (
        "standard error of each run's value (batch means): median {median}, max {max} "
        "({rel} % of the value, median)",
        "各次试验结果的标准误差（批均值法）：中位数 {median}，最大 {max}（中位数为结果的 {rel}%）",
    ),
    "se_replicates": (
        "standard error of a run's mean from its replicates: median {median}",
        "由重复试验得到的各次试验均值的标准误差：中位数 {median}",
    ),
    # rendered by a function in a language other than English (see _COMPUTED)
    "resp": ("{name}", "{name}"),
    "pool_rule": ("{rule}", "{rule}"),
    "levels_at": ("{levels}", "{levels}"),
    "names": ("{names}", "{names}"),
    "joined": ("{parts}", "{parts}"),
    "mean_term": ("(mean)", "（总平均值）"),
}


# web page (issue #22): the page's own words (shearer-doe ui); the tables' headers are the
# keys above
_WEB = {
    "ui_title": ("Orthogonal experiments: shearer walking unit", "正交试验设计：采煤机行走部"),
    "ui_language": ("Language", "语言"),
    "ui_page_design": ("Design", "试验设计"),
    "ui_page_results": ("Results", "试验结果"),
    "ui_page_analysis": ("Analysis", "分析"),
    "ui_page_report": ("Report", "报告"),
    "ui_page_lab": ("Lab data", "实验室数据"),
    "ui_page_sim": ("Simulation", "仿真"),
    "ui_folder": ("Working folder: {folder}", "工作目录：{folder}"),
    "ui_no_login": (
        "This page has no login: anyone who can reach {url} can use it.",
        "本页面没有登录：能访问 {url} 的人都可以使用它。",
    ),
    "ui_open": ("Open an experiment file", "打开试验文件"),
    "ui_spec_file": (
        "experiment.toml (relative to the working folder)",
        "试验文件 experiment.toml（相对于工作目录）",
    ),
    "ui_new": ("new experiment", "新建试验"),
    "ui_opened": ("opened {path}", "已打开 {path}"),
    "ui_name": ("Experiment name", "试验名称"),
    "ui_factors_levels": ("Factors and levels", "因素与水平"),
    "ui_levels": ("Levels", "水平"),
    "ui_levels_help": (
        "one factor per row; levels separated by commas (2, 4, 6, 8 or normal, pitching)",
        "每行一个因素；水平之间用逗号分隔（如 2, 4, 6, 8 或 正常, 俯仰）",
    ),
    "ui_interactions": ("Interactions (A*B, one per line)", "交互作用（如 A*B，每行一个）"),
    "ui_replicates": ("Replicates", "重复次数"),
    "ui_min_error_df": ("Error df at least", "误差自由度至少为"),
    "ui_randomise": (
        "Run order randomised with the seed (within each replicate)",
        "试验顺序按随机种子随机化（每次重复内）",
    ),
    "ui_array_choice": ("Orthogonal array", "正交表"),
    "ui_array_auto": ("auto (the smallest that fits)", "自动（能安排下的最小正交表）"),
    "ui_array_full": ("full factorial", "全面试验"),
    "ui_chosen": (
        "{array}: {runs} runs, {error_df} error df",
        "选用 {array}：共 {runs} 次试验，误差自由度 {error_df}",
    ),
    "ui_reason": ("Why: {reason}", "选表理由：{reason}"),
    "ui_save_spec": ("Save the experiment file", "保存试验文件"),
    "ui_save_as": ("Save as (relative to the working folder)", "保存为（相对于工作目录）"),
    "ui_saved": ("saved {path}", "已保存 {path}"),
    "ui_download_plan": ("Download the run sheet (plan.xlsx)", "下载试验方案表 plan.xlsx"),
    "ui_plan_first": ("Design the experiment first (page Design).", "请先在“试验设计”页安排试验。"),
    "ui_results_help": (
        "Runs in execution order. One column per response: type a result, or paste a column "
        "from Excel (click the first cell, Ctrl+V). An empty cell is a run without a result.",
        "按试验顺序排列。每个指标一列：逐个输入结果，或从 Excel 复制一列后粘贴"
        "（点选第一个单元格，Ctrl+V）。空白单元格表示该次试验尚无结果。",
    ),
    "ui_responses": ("Responses (comma-separated)", "试验指标（逗号分隔）"),
    "ui_load_results": ("Load a filled plan.xlsx or a CSV", "载入已填写的 plan.xlsx 或 CSV"),
    "ui_loaded": ("loaded {n} results from {name}", "已从 {name} 载入 {n} 个结果"),
    "ui_n_results": ("{n} of {total} results", "已有 {n}/{total} 个结果"),
    "ui_missing": ("Runs without a result: {runs}", "尚无结果的试验号：{runs}"),
    "ui_autosaved": ("results saved to {path}", "结果已保存到 {path}"),
    "ui_response": ("Response", "试验指标"),
    "ui_goal": ("Goal", "优化目标"),
    "ui_pool": ("Pooling into the error", "误差合并"),
    "ui_pool_none": ("none", "不合并"),
    "ui_pool_ms-below-error": ("MS below the error's", "均方小于误差均方的并入误差"),
    "ui_pool_f-below-2": ("F below 2", "F < 2 的并入误差"),
    "ui_pool_pool-half": ("the smaller half", "较小的一半并入误差"),
    "ui_sn": ("S/N ratio", "信噪比 S/N"),
    "ui_sn_none": ("no S/N", "不计算信噪比"),
    "ui_range_of": ("R from", "极差 R 取自"),
    "ui_effect_plots": ("Effect plots", "效应曲线图"),
    "ui_no_results": (
        "No results yet: type them on the page Results.",
        "尚无试验结果：请在“试验结果”页输入。",
    ),
    "ui_too_few": (
        "Not enough results for an analysis yet ({n} of {total}): {why}",
        "已有结果尚不足以分析（{n}/{total}）：{why}",
    ),
    "ui_prediction": (
        "Predicted {response} at the optimum {optimum}: {mean} (n_eff = {n_eff}); "
        "{level} % interval [{lo}, {hi}]; a confirmation of {r} run(s): [{clo}, {chi}]",
        "最优方案 {optimum} 下 {response} 的预测值：{mean}（有效重复数 n_eff = {n_eff}）；"
        "{level}% 置信区间 [{lo}, {hi}]；{r} 次验证试验的区间 [{clo}, {chi}]",
    ),
    "ui_no_prediction": ("No prediction: {why}", "不给出预测：{why}"),
    "ui_warnings": ("Notes", "注意"),
    "ui_report_lang": ("Report language", "报告语言"),
    "ui_make_report": ("Write the experiment report", "生成试验报告"),
    "ui_report_written": ("report written to {path}", "报告已写入 {path}"),
    "ui_download_html": ("Download report.html", "下载 report.html"),
    "ui_download_xlsx": ("Download report.xlsx", "下载 report.xlsx"),
    "ui_lab_help": (
        "An experiment.toml whose [lab] table points at the recordings (inside the working "
        "folder).",
        "含 [lab] 表的 experiment.toml（记录文件须在工作目录内）。",
    ),
    "ui_ingest": ("Read the recordings", "读取记录"),
    "ui_ingest_progress": ("reading run {done} of {total}", "正在读取第 {done}/{total} 个记录"),
    "ui_ingested": ("{good} runs read, {bad} bad", "读入 {good} 次试验，{bad} 次异常"),
    "ui_bad_runs": ("Bad runs", "异常试验"),
    "ui_use_results": ("Use as the results", "用作试验结果"),
    "ui_used": (
        "{n} response columns are now on the page Results",
        "{n} 个指标已放入“试验结果”页",
    ),
    "ui_no_lab": ("{path} has no [lab] table.", "{path} 没有 [lab] 表。"),
    "ui_sim_help": (
        "Runs the plan on the walking-unit model with short records, so that it finishes in "
        "seconds: {duration} s per run at a time step of {dt} s (the experiment's "
        "[simulation] table otherwise). For the analysis of record use shearer-doe run.",
        "在行走部振动模型上按试验方案仿真。为在数秒内完成，采用短记录：每次试验 {duration} s，"
        "时间步长 {dt} s（其余按试验文件的 [simulation] 表）。正式分析请用 shearer-doe run。",
    ),
    "ui_sim_duration": ("Record length per run (s)", "每次试验的记录时长 (s)"),
    "ui_sim_start": ("Simulate", "开始仿真"),
    "ui_sim_progress": ("{done} of {total} runs simulated", "已完成 {done}/{total} 次试验"),
    "ui_sim_done": (
        "{n} runs simulated ({skipped} unchanged), {failed} failed",
        "仿真 {n} 次试验（{skipped} 次无变化未重算），{failed} 次失败",
    ),
    "ui_sim_needs_model": (
        "The experiment file names no model (key model): nothing to simulate.",
        "试验文件未指定模型（model 键），无法仿真。",
    ),
    "ui_sim_save_first": (
        "Save the experiment file first (page Design): the simulation reads it.",
        "请先在“试验设计”页保存试验文件，仿真将读取它。",
    ),
    "ui_outside": ("{path} is outside the working folder.", "{path} 不在工作目录内。"),
    "ui_error": ("Error: {message}", "错误：{message}"),
}


def _build() -> Mapping[str, Mapping[str, str]]:
    out: dict[str, Mapping[str, str]] = {}
    for group in (_TABLE, _SECTIONS, _LABELS, _TEXTBOOK, _LOOP, _WEB):
        for key, (en, zh) in group.items():
            if key in out:  # pragma: no cover - caught by the catalogue test
                raise RuntimeError(f"duplicate message key {key!r}")
            out[key] = MappingProxyType({"en": en, "zh": zh})
    return MappingProxyType(out)


MESSAGES: Mapping[str, Mapping[str, str]] = _build()
"""Every message: key -> {"en": ..., "zh": ...} (read-only)."""


def check_lang(lang: object) -> str:
    """Return ``lang`` when it is a supported language code.

    Raises
    ------
    InvalidParameterError
        When ``lang`` is not one of :data:`LANGS`.
    """
    if lang not in LANGS:
        raise InvalidParameterError(f"`lang` must be one of {list(LANGS)}; got {lang!r}.")
    return str(lang)


def tr(key: str, lang: str = "en", /, **fields: object) -> str:
    """Return the text of message ``key`` in ``lang``, with ``{fields}`` filled in.

    Parameters
    ----------
    key : str
        A key of :data:`MESSAGES`.
    lang : {"en", "zh"}, default "en"
    **fields
        Values of the message's ``{placeholders}``.

    Returns
    -------
    str

    Raises
    ------
    InvalidParameterError
        For an unknown key or language, or a missing placeholder value.
    """
    check_lang(lang)
    if key not in MESSAGES:
        raise InvalidParameterError(
            f"`key` must be a message key of shearer_doe.i18n.MESSAGES; got {key!r}."
        )
    text = MESSAGES[key][lang]
    try:
        return text.format(**fields) if fields or "{" in text else text
    except KeyError as exc:
        raise InvalidParameterError(
            f"message {key!r} needs a value for {exc.args[0]!r}; got {sorted(fields)}."
        ) from None


def html_lang(lang: str) -> str:
    """Return the HTML ``lang`` attribute of a report in ``lang``: ``"en"`` or ``"zh-CN"``."""
    return _HTML_LANG[check_lang(lang)]


def catalogue(lang: str) -> dict[str, str]:
    """Return every message in ``lang``, key -> text (placeholders left in)."""
    check_lang(lang)
    return {key: texts[lang] for key, texts in MESSAGES.items()}


def translate_columns(
    frame: pd.DataFrame, lang: str, *, units: Mapping[str, str] | None = None
) -> pd.DataFrame:
    """Return a copy of ``frame`` with every column named by a message key shown in ``lang``.

    Columns that are not message keys (factor names, response names) are kept as they are.

    Parameters
    ----------
    frame : pandas.DataFrame
    lang : {"en", "zh"}
    units : mapping of str to str, optional
        Column -> unit appended in brackets (``{"mean": "m/s²"}`` gives ``均值 [m/s²]``).

    Returns
    -------
    pandas.DataFrame

    Examples
    --------
    >>> t = pd.DataFrame({"source": ["工况"], "ss": [1.0], "df": [3], "温度": [20]})
    >>> translate_columns(t, "zh").columns.tolist()
    ['方差来源', '平方和', '自由度', '温度']
    """
    check_lang(lang)
    units = dict(units or {})
    names = {}
    for col in frame.columns:
        text = MESSAGES[col][lang] if isinstance(col, str) and col in MESSAGES else str(col)
        names[col] = f"{text} [{units[col]}]" if units.get(col) else text
    return frame.rename(columns=names)


VALUE_KEYS: frozenset[str] = frozenset({"factor", "interaction", "empty", "error", "total"})
"""Cell values :func:`translate_values` translates: roles and the error and total rows."""


def translate_values(values: pd.Series, lang: str) -> pd.Series:
    """Return ``values`` with every role or row name of :data:`VALUE_KEYS` shown in ``lang``.

    Other entries (factor names, even one called ``k``) are kept as they are.

    Examples
    --------
    >>> translate_values(pd.Series(["工况", "error", "total"]), "zh").tolist()
    ['工况', '误差', '总和']
    """
    check_lang(lang)
    return values.map(lambda v: MESSAGES[v][lang] if isinstance(v, str) and v in VALUE_KEYS else v)


def display_width(text: object) -> int:
    """Return the width of ``text`` in terminal columns: East Asian wide characters count 2.

    Examples
    --------
    >>> display_width("F 值"), display_width("ss")
    (4, 2)
    """
    return sum(2 if unicodedata.east_asian_width(ch) in "WF" else 1 for ch in str(text))


def pad(text: object, width: int, align: str = "<") -> str:
    """Pad ``text`` to ``width`` terminal columns, counting CJK characters as 2.

    ``str.format`` counts characters, so ``f"{'工况':<14}"`` is two columns too wide in a
    terminal table.

    Parameters
    ----------
    text : object
    width : int
    align : {"<", ">", "^"}, default "<"

    Returns
    -------
    str

    Examples
    --------
    >>> pad("工况", 6) + "|", pad("A", 6) + "|"
    ('工况  |', 'A     |')
    """
    text = str(text)
    gap = max(0, width - display_width(text))
    if align == ">":
        return " " * gap + text
    if align == "^":
        return " " * (gap // 2) + text + " " * (gap - gap // 2)
    return text + " " * gap


# Chinese loop (issue #21): messages that keep their key, the language of the command line,
# p values as the textbooks print them, labels of responses and measuring points

LANG_ENV = "SHEARER_DOE_LANG"
"""Environment variable giving the default language of every command (``zh`` or ``en``)."""


class Message(str):
    """A catalogue message in English that remembers its key and fields.

    It is a ``str`` (the English text), so it goes wherever a note or an error message went
    before (``"; ".join(notes)``, JSON, ``str(exc)``); :func:`say` renders it in another
    language from the same key. Fields that are messages themselves are rendered too.

    Attributes
    ----------
    key : str
    fields : dict
    """

    key: str
    fields: dict

    def __new__(cls, key: str, fields: Mapping[str, object]) -> Message:
        """A message from its ``key`` and ``fields`` (the English text is formatted here)."""
        en = _COMPUTED_EN[key](fields) if key in _COMPUTED_EN else tr(key, "en", **fields)
        obj = super().__new__(cls, en)
        obj.key, obj.fields = key, dict(fields)
        return obj

    def __reduce__(self):
        return (Message, (self.key, self.fields))


def msg(key: str, /, **fields: object) -> Message:
    """Return message ``key`` with ``fields``: English text, renderable in any language.

    Examples
    --------
    >>> m = msg("note_pooled_no_df")
    >>> m, say(m, "zh")
    ('the pooled table still has no error df', '并入后仍无误差自由度')
    >>> say("a plain note stays as it is", "zh")
    'a plain note stays as it is'
    """
    return Message(key, fields)


def say(text: object, lang: str = "en") -> str:
    """Return ``text`` in ``lang``: a :class:`Message` from its key, anything else as it is.

    Fields that are messages are rendered in ``lang`` first, so a located error
    (``msg("err_not_a_number", where=msg("where_cell", ...), ...)``) is Chinese throughout.
    """
    check_lang(lang)
    if not isinstance(text, Message):
        return str(text)
    if lang == "en":
        return str(text)
    if text.key in _COMPUTED:
        return _COMPUTED[text.key](text.fields, lang)
    fields = {k: say(v, lang) if isinstance(v, Message) else v for k, v in text.fields.items()}
    return tr(text.key, lang, **fields)


def say_cells(frame: pd.DataFrame, lang: str) -> pd.DataFrame:
    """``frame`` with every :class:`Message` cell (a note in a table) rendered in ``lang``."""
    if lang == "en":
        return frame
    return frame.map(lambda v: say(v, lang) if isinstance(v, Message) else v)


def pooled_title(rule: str) -> Message:
    """The heading of a pooled ANOVA table: ``ANOVA pooled (ms-below-error)`` / 方差分析（...）."""
    return msg("title_anova_pooled", rule=msg("pool_rule", rule=rule))


def _levels_at(fields: Mapping[str, object], lang: str) -> str:
    levels = fields["levels"]
    items = levels.items() if isinstance(levels, Mapping) else []
    return "，".join(f"{k}={v}" for k, v in items) or tr("the_mean", lang)


def _names(fields: Mapping[str, object], lang: str) -> str:
    names = fields["names"]
    return "、".join(map(str, names)) if isinstance(names, (list, tuple)) else str(names)


def _joined(fields: Mapping[str, object], lang: str) -> str:
    parts = fields["parts"]
    return "；".join(say(p, lang) for p in parts) if isinstance(parts, (list, tuple)) else ""


# keys whose English text is not a template filled in
def _fewer_en(fields: Mapping[str, object]) -> str:
    parts = fields["parts"]
    items = [f"{c}={lev} ({n} of {m})" for c, lev, n, m in parts]  # type: ignore[attr-defined]
    return "k resting on fewer observations: " + ", ".join(items)


def _fewer_zh(fields: Mapping[str, object], lang: str) -> str:
    parts = fields["parts"]
    items = [f"{c}={lev}（{n}/{m}）" for c, lev, n, m in parts]  # type: ignore[attr-defined]
    return "以下 k 值所依据的试验结果少于完整表：" + "，".join(items)


_COMPUTED_EN = {
    "joined": lambda f: "; ".join(map(str, f["parts"])),
    "note_fewer_observations": _fewer_en,
}
_COMPUTED = {
    "note_fewer_observations": _fewer_zh,
    "names": _names,
    "joined": _joined,
    "resp": lambda f, lang: response_label(str(f["name"]), lang),
    "pool_rule": lambda f, lang: pool_rule_label(str(f["rule"]), lang),
    "levels_at": _levels_at,
}


def default_lang() -> str:
    """The language of the command line: ``SHEARER_DOE_LANG`` when it is ``zh`` or ``en``.

    Anything else (unset, empty, ``fr``) gives ``"en"``.
    """
    import os

    value = os.environ.get(LANG_ENV, "").strip().lower()
    return value if value in LANGS else "en"


def format_p(p: object, lang: str = "en") -> str:
    """A p value as the Chinese textbooks print it: ``< 0.01``, ``< 0.05`` or 3 digits.

    English keeps 4 significant digits (what every English table printed before).

    Examples
    --------
    >>> format_p(7.393e-05, "zh"), format_p(0.0179, "zh"), format_p(0.21734, "zh")
    ('< 0.01', '< 0.05', '0.217')
    >>> format_p(float("nan"), "zh"), format_p(7.393e-05, "en")
    ('', '7.393e-05')
    """
    import math

    if p is None or not isinstance(p, (int, float)) or isinstance(p, bool) or math.isnan(p):
        return ""
    if lang == "en":
        return f"{p:.4g}"
    if p < 0.01:
        return "< 0.01"
    if p < 0.05:
        return "< 0.05"
    return f"{p:.3g}"


def pool_rule_label(rule: str, lang: str = "en") -> str:
    """The name of a pooling rule in ``lang`` (English: the rule as typed).

    Examples
    --------
    >>> pool_rule_label("ms-below-error", "zh"), pool_rule_label("manual:A,B", "zh")
    ('均方不大于误差均方者并入', '手动并入：A, B')
    """
    check_lang(lang)
    if lang == "en":
        return rule
    if rule.startswith("manual"):
        sources = ", ".join(s for s in rule.partition(":")[2].split(",") if s)
        return tr("pool_manual", lang, sources=sources)
    key = f"pool_{rule}"
    return tr(key, lang) if key in MESSAGES else rule


_AXES = ("x", "y", "z")


def point_label(point: str, lang: str = "en", axis: str | None = None) -> str:
    """A measuring point (and axis) in ``lang``: ``前导向滑靴 X 向``; unknown points as named.

    English keeps the names as they are (``front_guide x``), as every English table did.

    Examples
    --------
    >>> point_label("front_guide", "zh", "x"), point_label("机身", "zh", "z")
    ('前导向滑靴 X 向', '机身 Z 向')
    >>> point_label("front_guide", "en", "x")
    'front_guide x'
    """
    check_lang(lang)
    if lang == "en":
        return point if axis is None else f"{point} {axis}"
    key = f"point_{point}"
    name = tr(key, lang) if key in MESSAGES else point
    if axis is None:
        return name
    return tr("point_axis", lang, point=name, axis=tr("axis_label", lang, axis=axis.upper()))


_METRIC_PREFIXES = tuple(
    sorted(
        (k.removeprefix("metric_") for k in _LOOP if k.startswith("metric_")),
        key=len,
        reverse=True,
    )
)


def response_label(name: str, lang: str = "en") -> str:
    """A response column in ``lang``: ``rms_front_guide_x`` -> ``前导向滑靴 X 向 RMS``.

    ``<metric>_<point>_<axis>`` (and ``<stick metric>_<point>``) name a metric of a measuring
    point; the point may be any name (a boot, ``机身``, ``body``), shown as it is when the
    catalogue does not know it. A standard error column ``<response>_se`` is labelled as one.
    Other names, and every name in English, are kept as they are.

    Examples
    --------
    >>> response_label("rms_front_guide_x", "zh")
    '前导向滑靴 X 向 RMS'
    >>> response_label("peak_机身_z", "zh"), response_label("stick_fraction_rear_flat", "zh")
    ('机身 Z 向 峰值', '后平滑靴 黏滞时间比')
    >>> response_label("磨损量", "zh"), response_label("rms_front_guide_x", "en")
    ('磨损量', 'rms_front_guide_x')
    """
    check_lang(lang)
    if lang == "en" or not isinstance(name, str):
        return name
    if name.endswith("_se") and len(name) > 3:
        inner = response_label(name[:-3], lang)
        return inner if inner == name[:-3] else tr("se_of", lang, response=inner)
    for metric in _METRIC_PREFIXES:
        rest = name.removeprefix(f"{metric}_")
        if rest == name or not rest:
            continue
        word = tr(f"metric_{metric}", lang)
        if metric.startswith(("stick_", "slip_")):
            return tr("metric_response", lang, point=point_label(rest, lang), metric=word)
        point, _, axis = rest.rpartition("_")
        if point and axis in _AXES:
            return tr("metric_response", lang, point=point_label(point, lang, axis), metric=word)
    return name
