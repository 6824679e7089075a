//! Hand-computable cases of the scale model.

use super::*;

fn tasks(works: &[f64], bytes: f64) -> Vec<SimTask> {
    works.iter().map(|&work| SimTask { work, bytes }).collect()
}

fn one_phase(works: &[f64], bytes: f64) -> Workload {
    Workload {
        phases: vec![SimPhase {
            name: "complete".into(),
            tasks: tasks(works, bytes),
        }],
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9 * b.abs().max(1.0)
}

#[test]
fn one_worker_takes_the_sum_of_its_tasks_and_of_every_overhead() {
    let work = one_phase(&[3.0, 2.0, 1.0], 100.0);
    let costs = Costs {
        launch: 1.0,
        finish: 0.5,
        per_message: 0.01,
        povray_idle: 0.7,
        network: Network {
            latency: 0.001,
            bandwidth: 1000.0,
        },
        ..Costs::ZERO
    };
    let o = simulate(&work, &Cluster::dedicated(&[1.0], 1), &costs);
    // Per task: hand-out, trip, idle, trace, trip back, result in (0.01 + 100 B at 1000 B/s).
    let per_task = 0.01 + 0.001 + 0.7 + 0.001 + 0.01 + 0.1;
    assert!(
        close(o.wall, 1.0 + 6.0 + 3.0 * per_task + 0.5),
        "{}",
        o.wall
    );
    assert_eq!(o.slot_tasks, [3]);
    assert!(close(o.manager_busy, 3.0 * (0.01 + 0.11)));
    assert!(close(o.result_bytes, 300.0));
    // At half speed the tracing takes twice as long; nothing else changes.
    let slow = simulate(&work, &Cluster::dedicated(&[0.5], 1), &costs);
    assert!(close(slow.wall - o.wall, 6.0), "{}", slow.wall);
}

#[test]
fn identical_tasks_share_out_evenly_over_staggered_workers() {
    let work = one_phase(&[2.0; 12], 0.0);
    let cluster = Cluster::dedicated(&[1.0; 4], 1);
    let ideal = simulate(&work, &cluster, &Costs::ZERO);
    assert!(close(ideal.wall, 6.0), "{}", ideal.wall);
    assert_eq!(ideal.slot_tasks, [3, 3, 3, 3]);
    // Worker k joins 0.5 k late, and stays that late: the last ends at 1.5 + 3 x 2.
    let staggered = Costs {
        stagger: 0.5,
        ..Costs::ZERO
    };
    let o = simulate(&work, &cluster, &staggered);
    assert!(close(o.wall, 7.5), "{}", o.wall);
    assert_eq!(o.slot_tasks, [3, 3, 3, 3]);
    assert!(close(o.phases[0].tail, 2.0), "the last hand-out at 5.5");
    // Idle in the tail: workers 0, 1, 2 end 1.5, 1 and 0.5 s before worker 3.
    assert!(
        close(o.phases[0].tail_idle, 3.0),
        "{}",
        o.phases[0].tail_idle
    );
    let p = point(&work, &cluster, &Costs::ZERO, 24.0);
    assert!(close(p.speedup, 4.0) && close(p.efficiency, 1.0), "{p:?}");
}

#[test]
fn the_manager_saturates_when_its_messages_outlast_the_tasks_per_worker() {
    // 0.1 s of the manager per task (out and in), 0.01 s of tracing on 10 workers: the
    // manager, not the workers, sets the pace.
    let work = one_phase(&[0.01; 100], 0.0);
    let cluster = Cluster::dedicated(&[1.0; 10], 1);
    let costs = Costs {
        per_message: 0.05,
        ..Costs::ZERO
    };
    let p = point(&work, &cluster, &costs, 1.0);
    assert!(p.wall >= 10.0 && p.wall < 10.2, "{}", p.wall);
    assert!(p.manager_load > 0.98, "{}", p.manager_load);
    // Far below saturation the workers set it: 100 x 0.01 / 10, plus one task's messages.
    let quick = Costs {
        per_message: 1e-4,
        ..Costs::ZERO
    };
    let p = point(&work, &cluster, &quick, 1.0);
    assert!(p.wall > 0.1 && p.wall < 0.105, "{}", p.wall);
    assert!(p.manager_load < 0.25, "{}", p.manager_load);
}

#[test]
fn the_managers_link_bounds_a_run_of_large_results() {
    // 1 MB a result at 10 MB/s: 0.1 s each, one after another, however many workers.
    let work = one_phase(&[0.001; 50], 1e6);
    let costs = Costs {
        network: Network {
            latency: 0.0,
            bandwidth: 1e7,
        },
        ..Costs::ZERO
    };
    let p = point(&work, &Cluster::dedicated(&[1.0; 20], 1), &costs, 1.0);
    assert!(p.wall > 5.0 && p.wall < 5.01, "{}", p.wall);
    assert!(p.link_load > 0.99, "{}", p.link_load);
}

#[test]
fn processes_on_one_host_share_its_cores() {
    let costs = Costs::ZERO;
    // Three processes of one second on two cores: each at 2/3 speed.
    let o = simulate(
        &one_phase(&[1.0; 3], 0.0),
        &Cluster::shared(3, 1, 2.0),
        &costs,
    );
    assert!(close(o.wall, 1.5), "{}", o.wall);
    // The third process ends early: the other two speed up from then on.
    let o = simulate(
        &one_phase(&[2.0, 2.0, 1.0], 0.0),
        &Cluster::shared(3, 1, 2.0),
        &costs,
    );
    // Until 1.5 s all at 2/3 (1 s of work each); then two left with 1 s each at full speed.
    assert!(close(o.wall, 2.5), "{}", o.wall);
    // Two ranks of two slots on a host of two cores: four at half speed.
    let o = simulate(
        &one_phase(&[1.0; 4], 0.0),
        &Cluster::shared(2, 2, 2.0),
        &costs,
    );
    assert!(close(o.wall, 2.0), "{}", o.wall);
}

#[test]
fn a_faster_worker_takes_more_of_the_tasks() {
    let work = one_phase(&[1.0; 10], 0.0);
    let o = simulate(&work, &Cluster::dedicated(&[3.0, 1.0], 1), &Costs::ZERO);
    assert!(o.slot_tasks[0] >= 7, "{:?}", o.slot_tasks);
    // The ideal is 10 / 4 = 2.5 s; the slow worker's last task may end up to 1 s later.
    assert!(o.wall >= 2.5 && o.wall <= 3.0, "{}", o.wall);
}

#[test]
fn largest_first_keeps_the_tail_short() {
    let cluster = Cluster::dedicated(&[1.0; 2], 1);
    let first = simulate(
        &one_phase(&[5.0, 1.0, 1.0, 1.0, 1.0, 1.0], 0.0),
        &cluster,
        &Costs::ZERO,
    );
    assert!(close(first.wall, 5.0), "{}", first.wall);
    assert_eq!(first.slot_tasks, [1, 5]);
    // The same tasks with the largest last: it starts at 2 s.
    let last = simulate(
        &one_phase(&[1.0, 1.0, 1.0, 1.0, 1.0, 5.0], 0.0),
        &cluster,
        &Costs::ZERO,
    );
    assert!(close(last.wall, 7.0), "{}", last.wall);
    assert!(close(last.phases[0].tail, 5.0));
}

#[test]
fn a_phase_starts_when_the_one_before_has_ended() {
    let work = Workload {
        phases: vec![
            SimPhase {
                name: "reference".into(),
                tasks: tasks(&[3.0], 0.0),
            },
            SimPhase {
                name: "windows".into(),
                tasks: tasks(&[1.0, 1.0], 0.0),
            },
        ],
    };
    let cluster = Cluster::dedicated(&[1.0; 2], 1);
    let o = simulate(&work, &cluster, &Costs::ZERO);
    assert!(close(o.wall, 4.0), "{}", o.wall);
    assert_eq!(o.slot_tasks, [2, 1]);
    let gap = Costs {
        between_phases: 0.5,
        ..Costs::ZERO
    };
    let o = simulate(&work, &cluster, &gap);
    assert!(
        close(o.wall, 4.5) && close(o.phases[1].start, 3.5),
        "{:?}",
        o.phases
    );
}

#[test]
fn a_worker_that_joins_after_the_agenda_emptied_takes_nothing() {
    let costs = Costs {
        stagger: 10.0,
        ..Costs::ZERO
    };
    let o = simulate(
        &one_phase(&[1.0; 3], 0.0),
        &Cluster::dedicated(&[1.0; 2], 1),
        &costs,
    );
    assert!(close(o.wall, 3.0), "{}", o.wall);
    assert_eq!(o.slot_tasks, [3, 0]);
}
