//! Reading HOA: every Spot file of the oracle (read in place from `../shared/oracle/spot/`),
//! the features of `hoa-features/` one by one, `--ABORT--`, label evaluation, deep nesting, and
//! golden diagnostics for the malformed inputs under `fixtures/hoa/invalid/` (each `NAME.hoa`
//! is rejected with exactly the text of `NAME.err`; `TLC_BLESS=1 cargo test --test hoa_parse`
//! rewrites the `.err` files; review the diff).

use std::path::{Path, PathBuf};

use tlc::hoa::{parse_hoa, AccCond, HoaAutomaton, Label};
use tlc::span::Source;

mod common;

/// Spot's automata, or `None` (the test skips) when `../shared` is not beside the repository.
fn oracle() -> Option<PathBuf> {
    common::shared_dir().map(|d| d.join("oracle/spot"))
}

fn hoa_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in read_dir(dir) {
        let path = entry.path();
        if path.is_dir() {
            hoa_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "hoa") {
            out.push(path);
        }
    }
}

#[track_caller]
fn parse(name: &str, text: &str) -> Vec<HoaAutomaton> {
    parse_hoa(&Source::new(name, text)).unwrap_or_else(|e| panic!("{name}:\n{}", e.render()))
}

fn feature(oracle: &Path, name: &str) -> Vec<HoaAutomaton> {
    let path = oracle.join("hoa-features").join(name);
    parse(name, &read(&path))
}

/// The text of `path`; a failure names the file.
#[track_caller]
fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The entries of the directory `dir`; a failure names it.
#[track_caller]
fn read_dir(dir: &Path) -> Vec<std::fs::DirEntry> {
    std::fs::read_dir(dir)
        .and_then(|d| d.collect::<std::io::Result<Vec<_>>>())
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
}

/// A file's name, for messages.
fn name_of(path: &Path) -> &str {
    path.file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_else(|| panic!("{} has no UTF-8 name", path.display()))
}

#[track_caller]
fn reject(text: &str) -> tlc::Error {
    match parse_hoa(&Source::new("t.hoa", text)) {
        Ok(a) => panic!("accepted {} automata from:\n{text}", a.len()),
        Err(e) => e,
    }
}

fn not(l: Label) -> Label {
    Label::Not(Box::new(l))
}

fn and(l: Label, r: Label) -> Label {
    Label::And(Box::new(l), Box::new(r))
}

fn or(l: Label, r: Label) -> Label {
    Label::Or(Box::new(l), Box::new(r))
}

/// The letters (over `aps` propositions) on which `label` holds.
fn letters(label: &Label, aps: u32, aliases: &[(String, Label)]) -> Vec<u64> {
    (0..1u64 << aps).filter(|&w| label.eval(w, aliases)).collect()
}

#[test]
fn every_oracle_file_parses() {
    let Some(oracle) = oracle() else { return };
    let mut files = Vec::new();
    hoa_files(&oracle, &mut files);
    files.sort();
    assert!(files.len() >= 440, "only {} HOA files under {}", files.len(), oracle.display());
    let mut automata = 0;
    for path in &files {
        let name = name_of(path);
        let text = read(path);
        let parsed = parse(name, &text);
        assert!(!parsed.is_empty(), "{name}: no automaton");
        for a in &parsed {
            automata += 1;
            // Spot lists every state, in order, and its header is consistent with its body.
            let ids: Vec<u32> = a.body.iter().map(|s| s.id).collect();
            let states = a.states.unwrap_or_else(|| panic!("{name}: no States: header"));
            assert_eq!(ids, (0..states).collect::<Vec<_>>(), "{name}");
            let end =
                text[..a.span.end].rfind("--END--").unwrap_or_else(|| panic!("{name}: no --END--"));
            assert_eq!(a.span.end, end + 7, "{name}");
            assert!(matches!(a.version.as_str(), "v1" | "v1.1"), "{name}");
        }
    }
    eprintln!("{} oracle files, {automata} automata", files.len());
}

#[test]
fn aliases_are_kept_and_resolved() {
    let Some(oracle) = oracle() else { return };
    let a = &feature(&oracle, "aliases_Hb.finite.hoa")[0];
    assert_eq!(a.aliases.len(), 8);
    assert_eq!(a.aliases[4], ("4".to_string(), and(and(Label::Ap(0), Label::Ap(1)), Label::Ap(2))));
    // @7 = !@6&!@5&...&!@0 is the set of letters none of @0..@6 covers.
    let covered: Vec<u64> = (0..7).flat_map(|k| letters(&a.aliases[k].1, 3, &a.aliases)).collect();
    let rest: Vec<u64> = (0..8).filter(|w| !covered.contains(w)).collect();
    assert_eq!(letters(&Label::Alias("7".into()), 3, &a.aliases), rest);
    // State 2 is deterministic and complete: every letter takes exactly one edge.
    let s2 = &a.body[2];
    assert_eq!(s2.edges[0].label, Some(Label::Alias("4".into())));
    for w in 0..8 {
        let taken = s2.edges.iter().filter(|e| e.label.as_ref().unwrap().eval(w, &a.aliases));
        assert_eq!(taken.count(), 1, "letter {w}");
    }
    assert_eq!(
        a.body[1].edges[0].label,
        Some(or(Label::Alias("4".into()), Label::Alias("1".into())))
    );
    assert_eq!(
        a.properties,
        ["trans-labels", "explicit-labels", "state-acc", "complete", "deterministic"]
    );
    let one_line = &feature(&oracle, "aliases_one_line_Hbl.hoa")[0];
    assert_eq!(one_line.aliases.len(), 4);
    assert_eq!(one_line.body.len(), 4);
}

#[test]
fn streams_hold_several_automata() {
    let Some(oracle) = oracle() else { return };
    let names: Vec<_> = feature(&oracle, "multi_automaton_stream.hoa")
        .into_iter()
        .map(|a| (a.name.unwrap(), a.acc_name.unwrap().0, a.body.len()))
        .collect();
    assert_eq!(
        names,
        [
            ("Fa".to_string(), "Buchi".to_string(), 2),
            ("Gb".to_string(), "all".to_string(), 1),
            ("a U b".to_string(), "Buchi".to_string(), 2)
        ]
    );
    let one_line = feature(&oracle, "one_line_Hl_two_automata.hoa");
    assert_eq!(one_line.len(), 2);
    let gb = &one_line[0];
    assert_eq!(gb.acc_name, Some(("generalized-Buchi".to_string(), vec!["2".to_string()])));
    assert_eq!(gb.acceptance_sets, 2);
    assert_eq!(
        gb.acceptance,
        AccCond::And(
            Box::new(AccCond::Inf { set: 0, negated: false }),
            Box::new(AccCond::Inf { set: 1, negated: false })
        )
    );
    let marks: Vec<_> = gb.body[0].edges.iter().map(|e| e.marks.clone()).collect();
    assert_eq!(marks, [None, Some(vec![0]), Some(vec![1]), Some(vec![0, 1])]);
    assert_eq!(one_line[1].name.as_deref(), Some("a U b"));
    assert_eq!(one_line[1].start, [[1]]);
    assert_eq!(one_line[1].body[0].marks, Some(vec![0]));
}

#[test]
fn quoted_names_are_unescaped() {
    let Some(oracle) = oracle() else { return };
    let a = &feature(&oracle, "quoted_ap_names_escapes.hoa")[0];
    assert_eq!(a.aps, ["a b", "G1", "c\"d", "e\\f"]);
    assert_eq!(a.name.as_deref(), Some(r#""a b" U ("G1" & "c\"d" & "e\\f")"#));
    // `0&!1 | 0&!2 | 0&!3`: AP 0 and not all of 1..3.
    let label = a.body[1].edges[1].label.as_ref().unwrap();
    let expected: Vec<u64> = (0..16).filter(|w| w & 1 == 1 && w & 0b1110 != 0b1110).collect();
    assert_eq!(letters(label, 4, &[]), expected);
}

#[test]
fn several_start_lines_and_state_names() {
    let Some(oracle) = oracle() else { return };
    let a = &feature(&oracle, "multi_initial_named_states.handwritten.hoa")[0];
    assert_eq!(a.start, [[0], [1]]);
    let names: Vec<_> = a.body.iter().map(|s| s.name.as_deref()).collect();
    assert_eq!(names, [Some("wait_a"), Some("wait_b"), Some("goal")]);
    assert_eq!(a.body[2].marks, Some(vec![0]));
    assert_eq!(a.body[0].marks, None);
    let merged = &feature(&oracle, "state_names_merged_initial.spot.hoa")[0];
    assert_eq!(merged.start.len(), 1);
}

#[test]
fn universal_branching() {
    let Some(oracle) = oracle() else { return };
    let a = &feature(&oracle, "univ_branch_alternating_cobuchi.hoa")[0];
    let targets: Vec<_> = a.body[0].edges.iter().map(|e| e.targets.clone()).collect();
    assert_eq!(targets, [vec![0], vec![0, 1, 2], vec![0, 2], vec![0, 1]]);
    assert_eq!(a.acceptance, AccCond::Fin { set: 0, negated: false });
    assert_eq!(feature(&oracle, "univ_initial_state.hoa")[0].start, [[0, 1]]);
}

#[test]
fn implicit_labels_read_letter_k() {
    let Some(oracle) = oracle() else { return };
    let a = &feature(&oracle, "implicit_labels_Hi.finite.hoa")[0];
    assert_eq!(a.aps, ["b", "a"]);
    let targets: Vec<Vec<u32>> =
        a.body.iter().map(|s| s.edges.iter().map(|e| e.targets[0]).collect()).collect();
    assert_eq!(targets, [vec![0, 0, 1, 2], vec![1, 2, 1, 2], vec![2, 2, 2, 2]]);
    for state in &a.body {
        assert_eq!(state.edges.len(), 4);
        for (k, edge) in state.edges.iter().enumerate() {
            assert_eq!(edge.label, None);
            assert_eq!(letters(&a.edge_label(state, k), 2, &[]), [k as u64]);
        }
    }
    let gb = &feature(&oracle, "implicit_labels_trans_acc_generalized_buchi_Hi.hoa")[0];
    let marks: Vec<_> = gb.body[0].edges.iter().map(|e| e.marks.clone()).collect();
    assert_eq!(marks, [None, Some(vec![0]), Some(vec![1]), Some(vec![0, 1])]);
}

#[test]
fn false_labels_state_labels_and_trivial_acceptance() {
    let Some(oracle) = oracle() else { return };
    let a = &feature(&oracle, "ltlf_final_dead_end_false_selfloop.finite.hoa")[0];
    assert_eq!(a.body[0].edges[0].label, Some(Label::False));
    assert_eq!(a.body[0].edges[0].targets, [0]);
    assert_eq!(a.body[2].edges[0].label, Some(Label::True));

    let k = &feature(&oracle, "state_labels_Hk_acc_all.hoa")[0];
    assert_eq!(k.acceptance_sets, 0);
    assert_eq!(k.acceptance, AccCond::True);
    assert_eq!(k.body[0].label, Some(Label::Ap(0)));
    assert_eq!(k.body[1].label, Some(and(Label::Ap(0), Label::Ap(1))));
    assert_eq!(k.body[1].edges[0].label, None);
    assert_eq!(k.edge_label(&k.body[1], 0), and(Label::Ap(0), Label::Ap(1)));

    let empty = &feature(&oracle, "false_state_without_edges.hoa")[0];
    assert!(empty.aps.is_empty() && empty.body[0].edges.is_empty());
    let none = &feature(&oracle, "true_colored_no_ap.hoa")[0];
    assert!(none.aps.is_empty());
}

#[test]
fn acceptance_conditions() {
    let Some(oracle) = oracle() else { return };
    let g = &feature(&oracle, "generic_acceptance_no_acc_name.hoa")[0];
    assert_eq!(g.acc_name, None);
    let inf = |set| Box::new(AccCond::Inf { set, negated: false });
    let fin = |set| Box::new(AccCond::Fin { set, negated: false });
    assert_eq!(
        g.acceptance,
        AccCond::And(Box::new(AccCond::Or(fin(0), inf(1))), Box::new(AccCond::Or(inf(2), fin(3))))
    );
    let p = &feature(&oracle, "parity_min_even_trans_acc.hoa")[0];
    assert_eq!(p.acc_name.as_ref().unwrap().0, "parity");
    assert_eq!(p.acc_name.as_ref().unwrap().1[..2], ["min".to_string(), "even".to_string()]);
}

#[test]
fn acceptance_expressions() {
    let src =
        Source::new("t.hoa", "HOA: v1 Acceptance: 2 (Fin(!0) | t) & Inf(!1) | f --BODY-- --END--");
    let a = &parse_hoa(&src).unwrap()[0];
    assert_eq!(
        a.acceptance,
        AccCond::Or(
            Box::new(AccCond::And(
                Box::new(AccCond::Or(
                    Box::new(AccCond::Fin { set: 0, negated: true }),
                    Box::new(AccCond::True)
                )),
                Box::new(AccCond::Inf { set: 1, negated: true })
            )),
            Box::new(AccCond::False)
        )
    );
    assert!(a.body.is_empty() && a.states.is_none() && a.start.is_empty());
}

#[test]
fn version_properties_and_other_headers() {
    let Some(oracle) = oracle() else { return };
    let v11 = &feature(&oracle, "hoa_v1.1_negated_properties_H1.1.hoa")[0];
    assert_eq!(v11.version, "v1.1");
    assert!(v11.properties.contains(&"!complete".to_string()));
    let game = &feature(&oracle, "game_spot_state_player.hoa")[0];
    assert_eq!(
        game.other_headers,
        [
            ("spot-state-player".to_string(), "0 1".to_string()),
            ("controllable-AP".to_string(), "0".to_string())
        ]
    );
    let hl = &feature(&oracle, "highlight_states_edges_H1.1.hoa")[0];
    assert_eq!(
        hl.other_headers[1],
        ("spot.highlight.edges".to_string(), "1 2 2 2 3 2".to_string())
    );
    let words = &feature(&oracle, "check_all_accepted_rejected_words.hoa")[0];
    assert_eq!(
        words.other_headers[0],
        ("spot-accepted-word".to_string(), "\"a & b; a & b; cycle{!a & !b}\"".to_string())
    );
    let mealy = &feature(&oracle, "mealy_controllable_ap.hoa")[0];
    assert_eq!(mealy.other_headers, [("controllable-AP".to_string(), "1".to_string())]);
}

#[test]
fn unknown_headers_are_kept() {
    let tool = parse(
        "t.hoa",
        "HOA: v1 tool: \"ltl2tgba\" \"2.12\" x-flag: t 3 foo \"s\" Acceptance: 0 t --BODY-- --END--",
    );
    assert_eq!(
        tool[0].other_headers,
        [
            ("tool".to_string(), "\"ltl2tgba\" \"2.12\"".to_string()),
            ("x-flag".to_string(), "t 3 foo \"s\"".to_string())
        ]
    );
}

#[test]
fn aborted_automata_are_skipped() {
    let text = "HOA: v1 name: \"first\" States: 2 Start: 0 AP: 1 \"a\" Acceptance: 1 Inf(0)
--BODY--
State: 0 {0}
[0] 1
/* the producer gave up here; this edge and the missing state are never checked */
[!0] 7 --ABORT--
HOA: v1 name: \"second\" States: 1 Start: 0 AP: 1 \"a\" Acceptance: 1 Inf(0)
--BODY-- State: 0 {0} [t] 0 --END--
HOA: v1 States: --ABORT--
--ABORT--
HOA: v1 name: \"third\" Acceptance: 0 t --BODY-- --END--";
    let automata = parse("t.hoa", text);
    let names: Vec<_> = automata.iter().map(|a| a.name.as_deref().unwrap()).collect();
    assert_eq!(names, ["second", "third"]);
    assert_eq!(automata[0].body[0].edges[0].label, Some(Label::True));
    // `foo--ABORT--` is an identifier, not an abort.
    let kept = parse("t.hoa", "HOA: v1 x: foo--ABORT-- Acceptance: 0 t --BODY-- --END--");
    assert_eq!(kept[0].other_headers, [("x".to_string(), "foo--ABORT--".to_string())]);
    assert!(parse("t.hoa", " /* nothing */ \n").is_empty());
}

#[test]
fn layout_and_comments_do_not_matter() {
    let text = "HOA:/*a/*nested*/comment*/v1\nStates:\n2 Start: 0\n&\n1 AP: 2\n\"p\"\n\"q\"
Alias: @both 0 & 1 Alias: @any @both|!@both
Acceptance: 1\nInf(\n0\n) --BODY-- State: 0 \"s0\" {\n0\n} [ ( @any ) & !( 0 | 1 ) ] 1 & 0 { 0 }
State:1[f]1--END--";
    let a = &parse("t.hoa", text)[0];
    assert_eq!(a.start, [[0, 1]]);
    assert_eq!(a.aps, ["p", "q"]);
    let edge = &a.body[0].edges[0];
    assert_eq!(edge.targets, [1, 0]);
    assert_eq!(edge.marks, Some(vec![0]));
    assert_eq!(letters(edge.label.as_ref().unwrap(), 2, &a.aliases), [0]);
    assert_eq!(&text[edge.span.start..edge.span.end], "[ ( @any ) & !( 0 | 1 ) ] 1 & 0 { 0 }");
    assert_eq!(&text[a.body[1].span.start..a.body[1].span.end], "State:1[f]1");
    assert_eq!(a.span, tlc::span::Span::new(0, text.len()));
}

#[test]
fn label_precedence_and_eval() {
    let text = "HOA: v1 AP: 3 \"a\" \"b\" \"c\" Alias: @a 0 Alias: @nb !1
Acceptance: 0 t --BODY-- State: 0
[!0 & 1 | 2] 0 [!(0 & 1) | 2] 0 [0 & !!1 & 2] 0 [@a & @nb | t & f] 0 [0 | 1 & 2] 0 --END--";
    let a = &parse("t.hoa", text)[0];
    let labels: Vec<&Label> = a.body[0].edges.iter().map(|e| e.label.as_ref().unwrap()).collect();
    assert_eq!(*labels[0], or(and(not(Label::Ap(0)), Label::Ap(1)), Label::Ap(2)));
    assert_eq!(*labels[4], or(Label::Ap(0), and(Label::Ap(1), Label::Ap(2))));
    assert_eq!(letters(labels[0], 3, &a.aliases), [2, 4, 5, 6, 7]);
    assert_eq!(letters(labels[1], 3, &a.aliases), [0, 1, 2, 4, 5, 6, 7]);
    assert_eq!(letters(labels[2], 3, &a.aliases), [7]);
    assert_eq!(letters(labels[3], 3, &a.aliases), [1, 5]);
    assert_eq!(letters(labels[4], 3, &a.aliases), [1, 3, 5, 6, 7]);
    // Letters above bit 63 and unknown aliases are false; later aliases are not in scope.
    assert!(!Label::Ap(64).eval(u64::MAX, &[]));
    assert!(!Label::Alias("x".into()).eval(0, &[]));
    let cyclic = [("x".to_string(), Label::Alias("x".into()))];
    assert!(!Label::Alias("x".into()).eval(0, &cyclic));
    assert_eq!(Label::letter(0, 0), Label::True);
    assert_eq!(letters(&Label::letter(5, 3), 3, &[]), [5]);
}

#[test]
fn long_chains_stay_shallow_and_deep_nesting_is_an_error() {
    // 100000 conjuncts and a chain of 20000 aliases read and evaluate without recursion trouble.
    let chain = vec!["0"; 100_000].join("&");
    let mut text = String::from("HOA: v1 AP: 1 \"a\" Alias: @a0 0\n");
    for k in 1..20_000 {
        text.push_str(&format!("Alias: @a{k} !@a{}\n", k - 1));
    }
    text.push_str(&format!(
        "Acceptance: 1 {} --BODY-- State: 0 [{chain}] 0 [@a19999] 0 --END--",
        vec!["Inf(0)"; 100_000].join("|")
    ));
    let a = &parse("t.hoa", &text)[0];
    assert_eq!(letters(a.body[0].edges[0].label.as_ref().unwrap(), 1, &a.aliases), [1]);
    assert_eq!(letters(a.body[0].edges[1].label.as_ref().unwrap(), 1, &a.aliases), [0]);

    let head = "HOA: v1 AP: 1 \"a\" Acceptance: 1 ";
    for text in [
        format!(
            "{head}Inf(0) --BODY-- State: 0 [{}0{}] 0 --END--",
            "(".repeat(100_000),
            ")".repeat(100_000)
        ),
        format!("{head}Inf(0) --BODY-- State: 0 [{}0] 0 --END--", "!".repeat(100_000)),
        format!("{head}{}Inf(0){} --BODY-- --END--", "(".repeat(100_000), ")".repeat(100_000)),
        format!("{head}t Alias: @x {}0 --BODY-- --END--", "!(".repeat(50_000)),
        format!("{head}Inf(0) --BODY-- State: 0 [{}", "(".repeat(100_000)),
    ] {
        let err = reject(&text);
        assert_eq!(err.kind(), tlc::ErrorKind::TooDeep, "{}", err.render());
    }
    // 256 levels are fine.
    let ok = format!(
        "{head}Inf(0) --BODY-- State: 0 [{}0{}] 0 --END--",
        "(".repeat(256),
        ")".repeat(256)
    );
    parse("t.hoa", &ok);
}

#[test]
fn other_errors() {
    for (text, message) in [
        ("HOA: v1 Acceptance: 0 t --BODY-- State: 0 [0] 0 --END--", "atomic proposition 0 is out of range"),
        ("HOA: v1 Acceptance: 0 t --BODY-- State: 0 1 --END--", "edge to undefined state 1"),
        ("HOA: v1 Start: 3 Acceptance: 0 t --BODY-- State: 0 --END--", "undefined initial state 3"),
        ("HOA: v1 States: 1 Acceptance: 0 t --BODY-- State: 0 State: 0 --END--", "state 0 is defined twice"),
        ("HOA: v1 States: 1 Acceptance: 0 t --BODY-- State: 1 --END--", "state number 1 is out of range"),
        ("HOA: v1 Acceptance: 0 t --BODY-- State: 0 {0} --END--", "acceptance set 0 is out of range"),
        ("HOA: v1 Acceptance: 0 t Acceptance: 0 t --BODY-- --END--", "duplicate `Acceptance:` header"),
        ("HOA: v1 name: \"a\" name: \"b\" Acceptance: 0 t --BODY-- --END--", "duplicate `name:` header"),
        ("HOA: v1 tool: \"a\" tool: \"b\" Acceptance: 0 t --BODY-- --END--", "duplicate `tool:` header"),
        ("HOA: v1 acc-name: all acc-name: all Acceptance: 0 t --BODY-- --END--", "duplicate `acc-name:` header"),
        ("HOA: v1 HOA: v1 Acceptance: 0 t --BODY-- --END--", "duplicate `HOA:` header"),
        ("HOA: v2 Acceptance: 0 t --BODY-- --END--", "unsupported HOA version `v2`"),
        ("HOA: v1 AP: 2 \"a\" \"a\" Acceptance: 0 t --BODY-- --END--", "atomic proposition \"a\" is named twice"),
        ("HOA: v1 Alias: @a t Alias: @a f Acceptance: 0 t --BODY-- --END--", "alias `@a` is defined twice"),
        ("HOA: v1 Alias: @b @a Alias: @a t Acceptance: 0 t --BODY-- --END--", "alias `@a` is used before its definition"),
        ("HOA: v1 AP: 1 \"a\" Acceptance: 0 t --BODY-- State: [0] 0 [0] 0 --END--", "state 0 has a state label, so its edges cannot have labels"),
        ("HOA: v1 AP: 1 \"a\" Acceptance: 0 t --BODY-- State: 0 [0] 0 0 --END--", "state 0 mixes labeled and unlabeled edges"),
        ("HOA: v1 Acceptance: 0 t --BODY-- 0 --END--", "edge before the first `State:`"),
        ("HOA: v1 States: 01 Acceptance: 0 t --BODY-- --END--", "malformed integer `01`"),
        ("HOA: v1 States: 2147483648 Acceptance: 0 t --BODY-- --END--", "integer `2147483648` is too large"),
        ("HOA: v1 name: \"x Acceptance: 0 t --BODY-- --END--", "unclosed string"),
        ("HOA: v1 /* /* */ Acceptance: 0 t --BODY-- --END--", "unclosed comment"),
        ("HOA: v1 Acceptance: 0 t --BODY-- --END-", "unknown marker `--END-`"),
        ("HOA: v1 Acceptance: 1 Rabin(0) --BODY-- --END--", "unknown acceptance primitive `Rabin`"),
        ("HOA: v1 Acceptance: 0 t --END--", "`--END--` before `--BODY--`"),
        ("HOA: v1 Acceptance: 0 t State: 0 --BODY-- --END--", "`State:` in the header"),
        ("HOA: v1 Acceptance: 0 t --BODY-- --END-- States: 1", "expected `HOA:`, found `States:`"),
        ("HOA: v1 Acceptance: 0 t --BODY-- State: 0 --END-- HOA: v1", "unexpected end of input in the header of an automaton: expected a header item or `--BODY--`"),
        ("HOA: v1 AP: 1 \"a\" Acceptance: 0 t --BODY-- State: 0 [0 & a] 0 --END--", "expected a label (`t`, `f`, an atomic proposition number, an alias, `!` or `(`), found `a`"),
        ("HOA: v1 Acceptance: 0 t --BODY-- State: 0 [(t] 0 --END--", "expected `&`, `|` or `)`, found `]`"),
        ("HOA: v1 Acceptance: 0 t # --BODY-- --END--", "unexpected character `#`"),
    ] {
        let err = reject(text);
        assert_eq!(err.message(), message, "{text}\n{}", err.render());
        assert_eq!(err.kind(), tlc::ErrorKind::BadHoa, "{text}");
    }
    // Without `States:`, the `State:` lines define the states.
    let a = parse("t.hoa", "HOA: v1 Start: 1 Acceptance: 0 t --BODY-- State: 1 0 State: 0 --END--");
    assert_eq!(a[0].states, None);
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/hoa/invalid")
}

#[test]
fn every_invalid_fixture_renders_as_its_golden() {
    let mut inputs: Vec<PathBuf> = read_dir(&fixtures())
        .into_iter()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "hoa"))
        .collect();
    inputs.sort();
    assert!(inputs.len() >= 20, "fixtures missing from {}", fixtures().display());
    let mut failures = Vec::new();
    for input in &inputs {
        let name = name_of(input);
        let text = read(input);
        let rendered = match parse_hoa(&Source::new(name, text)) {
            Ok(_) => {
                failures.push(format!("{name} was accepted"));
                continue;
            }
            Err(e) => e.render(),
        };
        common::check_golden(input, &rendered, &mut failures);
    }
    let orphans: Vec<_> = read_dir(&fixtures())
        .into_iter()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "err") && !p.with_extension("hoa").exists())
        .collect();
    assert!(orphans.is_empty(), "golden files without input: {orphans:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn no_input_makes_the_parser_panic() {
    let Some(oracle) = oracle() else { return };
    // Every prefix and many one-character edits of a few feature files are read or rejected,
    // and every rejection renders.
    let inserts = [
        "[",
        "]",
        "{",
        "}",
        "(",
        ")",
        "&",
        "|",
        "!",
        "@",
        "\"",
        "/*",
        "*/",
        "-",
        ":",
        "0",
        "9999999999",
        "t",
        " ",
        "\n",
        "--ABORT--",
        "--END--",
        "State:",
        "HOA:",
        "é",
    ];
    for name in [
        "aliases_one_line_Hbl.hoa",
        "univ_branch_alternating_cobuchi.hoa",
        "implicit_labels_trans_acc_generalized_buchi_Hi.hoa",
        "quoted_ap_names_escapes.hoa",
    ] {
        let text = read(&oracle.join("hoa-features").join(name));
        let cuts: Vec<usize> = (0..=text.len()).filter(|&k| text.is_char_boundary(k)).collect();
        for &k in &cuts {
            let inputs = std::iter::once(text[..k].to_string())
                .chain(inserts.iter().map(|s| format!("{}{s}{}", &text[..k], &text[k..])))
                .chain(
                    cuts.iter().find(|&&j| j > k).map(|&j| format!("{}{}", &text[..k], &text[j..])),
                );
            for input in inputs {
                if let Err(e) = parse_hoa(&Source::new(name, input.as_str())) {
                    assert!(e.render().starts_with("error: "));
                }
            }
        }
    }
}
