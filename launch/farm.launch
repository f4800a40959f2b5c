<?xml version="1.0"?>
<!-- The whole system: the garden runs itself.
       roslaunch farmbot_rosplan farm.launch [garden:=small|large|FILE] [domain:=auto|cost|classical|task|numeric|processes]
           [planner:=NAME] [planner_time_limit:=S] [route:=true|false] [transitions:=N] [time_scale:=X] [seed:=N] [sim:=true|false]
           [app:=FILE] [ns:=NAME device:=ID broker:=true|false]
     sim:=true (default) starts a private mosquitto on loopback and the simulated FarmBot;
     sim:=false connects the action interface to a real FarmBot, credentials from the environment
     (FARMBOT_TOKEN, or FARMBOT_EMAIL + FARMBOT_PASSWORD: start with farm_launch; or FARMBOT_CREDENTIALS). -->
<launch>
  <!-- roslaunch logs every node's whole environment: secrets are blanked for every node here, and
       farm_launch hands them over in a private socket named by FARMBOT_CREDENTIALS. -->
  <env name="FARMBOT_TOKEN" value="" />
  <env name="FARMBOT_EMAIL" value="" />
  <env name="FARMBOT_PASSWORD" value="" />
  <env name="FARMBOT_MQTT_PASSWORD" value="" />
  <!-- Several FarmBots on one ROS master (docs/multi_farmbot.md): ns:=bed_a runs every node but the
       MQTT broker under /bed_a/ (ROSPlan's names become /bed_a/rosplan_knowledge_base/...), with its own
       work_dir and store; device:= names its FarmBot on MQTT (bot/<device>/...). broker:=false joins the
       broker another launch started (its /mqtt_broker/port, or mqtt_port:=). "" = the root namespace. -->
  <arg name="ns" default="" />
  <arg name="broker" default="true" />
  <arg name="garden" default="small" />
  <!-- auto: by the garden's size, said at start (garden/choice.py): the thesis's cost domain up to 50
       positions, the task-level domain above; an explicit domain:= always wins -->
  <arg name="domain" default="auto" />
  <!-- lama-first on the cost domain (README, "Which planner by default"): the route optimiser replaces LAMA's
       route in every transition, so LAMA's 5 s of anytime search bought 0.1 % of move time for 2x the wall time;
       planner:=lama is the thesis's configuration (bench_simulation runs it) -->
  <!-- domain:=numeric: Kairos, domain:=processes (PDDL+): ENHSP, each chosen by measurement (docs/results.md,
       "Moisture as a number": Kairos plans the numeric domain 3-5x faster; on processes it is faster on the small
       garden but took 20-31 s for the large garden's watering against ENHSP's 6-17 s), and no fallback (only these
       two read :numeric-fluents, and a run never falls back to another domain; issue 21) -->
  <arg name="planner" default="$(eval {'cost': 'lama-first', 'auto': 'lama-first', 'numeric': 'kairos', 'processes': 'enhsp'}.get(arg('domain'), 'ff'))" />
  <arg name="fallback_planner" default="$(eval '' if arg('domain') in ('numeric', 'processes') else 'lama-first')" />
  <!-- "" = the nodes' one default (farmbot_rosplan.params.PLANNER_TIME_LIMIT, 5 s), or the domain's own
       (params.DOMAIN_TIME_LIMITS: domain:=numeric and processes 30 s: a watering of the large garden on processes took up to 20 s) -->
  <arg name="planner_time_limit" default="" />
  <!-- the route optimiser after every planner (docs/routes.md): a plan is replaced only by a valid, cheaper one -->
  <arg name="route" default="true" />
  <arg name="transitions" default="21" />
  <!-- inf = event time: the device's clock advances by the duration of each command, so the
       garden (moisture, weeds) ages by the work done and not by planning time; a number runs
       the device that many times faster than real time (1 = real time). -->
  <arg name="time_scale" default="inf" />
  <!-- A program with a Schedule (docs/calendar.md): the simulated garden's date and time at start,
       ISO 8601 with an offset (2026-06-01T05:00:00+02:00); "" = now -->
  <arg name="start_time" default="" />
  <arg name="seed" default="1" />
  <arg name="sim" default="true" />
  <arg name="device" default="device_1" />
  <arg name="mqtt_host" default="127.0.0.1" />
  <arg name="mqtt_port" default="0" />
  <arg name="max_replans" default="2" />
  <arg name="action_timeout" default="900" />
  <arg name="work_dir" default="$(eval '/tmp/farmbot_rosplan/farm' + ('/' + str(arg('ns')) if arg('ns') else ''))" />
  <arg name="report_path" default="$(arg work_dir)/report.json" />
  <arg name="shutdown_on_finish" default="true" />
  <!-- The simulated garden: "" = the garden model's own values (sim/garden_state.py), the thesis's
       VIII-B3/B4 values (moisture 20 %, -0.02 %/s, +10 % per watering, threshold 50 %; a weed
       spawns around each plant with probability 0.1 every 20 s within 100 mm). Weeds stay at plant
       level in the planning problem (pddl/README.md, "Weeds"), so a weeding plan does not grow
       with the weeds. -->
  <arg name="moisture_initial" default="" />
  <arg name="moisture_loss_per_second" default="" />
  <arg name="moisture_per_watering" default="" />
  <arg name="weed_period" default="" />
  <arg name="weed_spawn_probability" default="" />
  <arg name="weed_spawn_radius" default="" />
  <arg name="wait_for_applicable" default="0" />
  <!-- SIGINT/SIGTERM stop the run after the action in progress, given this many seconds to finish
       (then it is cancelled); keep it a few seconds below roslaunch's 15 s SIGINT timeout -->
  <arg name="stop_grace" default="8" />
  <!-- The gardener's own program (README, "Your own program"): a JSON file in the thesis's format
       or a compact foreach template; "" = the thesis's program on the garden. Checked against the
       domain and the garden before any node starts. -->
  <arg name="app" default="" />
  <!-- The farm store (README, "State that survives a restart"): SQLite, saved at every step.
       resume:=true goes on from it (same garden, domain and program, or it is refused);
       otherwise a new one is started and an existing file is kept as STATE_DB.old; none = no store. -->
  <arg name="state_db" default="$(arg work_dir)/farm.db" />
  <arg name="resume" default="false" />
  <!-- The live view in a browser (farm_view): view_port 0 = a free port (the default with ns:=); it
       prints its URL. -->
  <arg name="view" default="true" />
  <arg name="view_port" default="$(eval 0 if arg('ns') else 8080)" />
  <arg name="view_host" default="127.0.0.1" />

  <!-- Each node's log file (ROS_HOME/log/<run_id>/<node>-*.log) rotates at log_max_mb with 2 backups
       (config/python_logging.conf; Debian's default is 50 MB with 4), so a run without end keeps at
       most 3 x log_max_mb per node (README, "Runs without end"). -->
  <arg name="log_max_mb" default="10" />

  <!-- Before anything else, every settable argument once: checked with the parser of the node parameter
       it becomes, the planner against the domain, sim:=false's credentials, and (plain roslaunch: its
       command line) names farm.launch does not declare; a refusal is one line and stops roslaunch
       before any node starts (farmbot_rosplan.launchcheck). Then, the garden loaded once, it writes into
       work_dir what the nodes start from: params.yaml, each node's parameters made from the arguments
       (farmbot_rosplan.launchparams, the one place that says which argument becomes which parameter),
       loaded at the end of this file; the APP's initial world (thesis VII-C2) for the KB; the APP
       instantiated on the garden (app.json); and the farm store, new or (resume:=true) checked. -->
  <group ns="$(eval arg('ns') or '/')">
    <param name="farm/launch_check" command="$(find farmbot_rosplan)/scripts/prepare_world -o $(arg work_dir)/params.yaml --what check ns:='$(arg ns)' broker:='$(arg broker)' garden:='$(arg garden)' domain:='$(arg domain)' planner:='$(arg planner)' fallback_planner:='$(arg fallback_planner)' planner_time_limit:='$(arg planner_time_limit)' route:='$(arg route)' transitions:='$(arg transitions)' time_scale:='$(arg time_scale)' start_time:='$(arg start_time)' seed:='$(arg seed)' sim:='$(arg sim)' device:='$(arg device)' mqtt_host:='$(arg mqtt_host)' mqtt_port:='$(arg mqtt_port)' max_replans:='$(arg max_replans)' action_timeout:='$(arg action_timeout)' work_dir:='$(arg work_dir)' report_path:='$(arg report_path)' shutdown_on_finish:='$(arg shutdown_on_finish)' moisture_initial:='$(arg moisture_initial)' moisture_loss_per_second:='$(arg moisture_loss_per_second)' moisture_per_watering:='$(arg moisture_per_watering)' weed_period:='$(arg weed_period)' weed_spawn_probability:='$(arg weed_spawn_probability)' weed_spawn_radius:='$(arg weed_spawn_radius)' wait_for_applicable:='$(arg wait_for_applicable)' stop_grace:='$(arg stop_grace)' app:='$(arg app)' state_db:='$(arg state_db)' resume:='$(arg resume)' view:='$(arg view)' view_port:='$(arg view_port)' view_host:='$(arg view_host)' log_max_mb:='$(arg log_max_mb)'" />
  </group>

  <!-- rospy asks the master for this parameter at every log line while it is unset (its cache keeps
       only values that exist): one XML-RPC round trip and one master.log line per message, 8 KB of
       master.log per transition. Set, it is read once per node. -->
  <param name="/rosout_disable_topics_generation" value="false" />
  <env name="FARMBOT_ROSPLAN_LOG_MAX_BYTES" value="$(eval int(float(arg('log_max_mb')) * 1000000))" />
  <env name="ROS_PYTHON_LOG_CONFIG_FILE" value="$(find farmbot_rosplan)/config/python_logging.conf" />

  <group if="$(eval arg('sim') and arg('broker'))">
    <include file="$(find farmbot_rosplan)/launch/includes/mqtt_broker.launch" />
  </group>

  <!-- Everything else in the namespace (not indented, to keep the file's history readable); every
       name below and in the includes is relative. -->
  <group ns="$(eval arg('ns') or '/')">

  <!-- the resume sync: a value left by an earlier launch on the same master (the same /run_id) is not this one's -->
  <param name="farmbot_action_interface/synced" value="" />

  <!-- The nodes. Their parameters are not passed here: each comes from one argument by way of
       params.yaml (loaded last, below), which takes the place of the includes' own defaults. -->
  <include file="$(find farmbot_rosplan)/launch/planning_system.launch">
    <!-- every node the run needs; the simulated device and the view are not (a device may reboot: the action
         interface notices and waits for it; issue 22) -->
    <arg name="required" value="true" />
  </include>
  <include if="$(arg sim)" file="$(find farmbot_rosplan)/launch/includes/farmbot_sim.launch" />
  <include file="$(find farmbot_rosplan)/launch/includes/farmbot_action_interface.launch">
    <arg name="required" value="true" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/app_controller.launch" />
  <include if="$(arg view)" file="$(find farmbot_rosplan)/launch/includes/farm_view.launch" />

  <!-- every node's parameters as the arguments made them (the launch check wrote the file above, while
       this file was read): farmbot_rosplan.launchparams.FEEDS says which argument becomes which parameter -->
  <rosparam command="load" file="$(arg work_dir)/params.yaml" />
  </group>
</launch>
